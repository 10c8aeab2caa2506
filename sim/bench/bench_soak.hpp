#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace aa::bench {

struct SoakBenchOptions {
  double hours = 24.0;  // simulated
  uint64_t seed = 1;
  std::optional<std::string> json_path;
  // Prints the firmware's alignment and fault events between these times
  // (simulated s), with the true pointing loss and RSL: the story of one
  // failure, without a scenario to write for it. Empty: none.
  std::vector<double> trace_s;
};

// One long run of the firmware in the loop: random slips (in-lobe, near,
// gross), rain, wind and power losses for `hours` simulated hours. Prints
// heap and RSS per hour (growth after the first hour), every alignment's
// outcome and duration, and cross-checks of the counters; exit status 1 when
// a check fails.
int run_soak_bench(const SoakBenchOptions& options);

}  // namespace aa::bench
