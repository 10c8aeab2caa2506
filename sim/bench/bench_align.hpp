#pragma once
#include <optional>
#include <string>
#include <vector>

namespace aa::bench {

struct AlignBenchOptions {
  int seeds = 200;                // per class, for the firmware
  int baseline_seeds = 20;        // per class, for the paper's approach (slow by design)
  double noise_db_rms = 0.3;
  double resolution_db = 0.1;
  std::optional<std::string> json_path;
  std::optional<std::string> only_class;  // in_lobe, near or gross; all when empty
  std::vector<std::string> sets;          // scenario keys for every run (aa-sim's --set), e.g. antenna.taper_p=0
};

// Random slips in three classes (in-lobe, near, gross), realigned by the
// firmware; side by side the paper's threshold comparator with its PID
// variants, and an oracle that knows the offset and moves time-optimally.
int run_align_bench(const AlignBenchOptions& options);

}  // namespace aa::bench
