#pragma once
#include <cstdint>
#include <optional>
#include <string>

namespace aa::bench {

struct EnvelopeBenchOptions {
  int runs = 1000;                         // per disturbance class
  uint64_t seed = 20240901;                // base seed; run i of class c draws from (seed, c, i)
  std::optional<std::string> only_class;   // one class only
  int jobs = 1;                            // runs in parallel threads
  std::optional<std::string> json_path;    // every run, with the aa-sim line that reproduces it
  // Only write the runs, one JSON object a line, as aa-sim runs them to the
  // same end (aa-campaign's [envelope] specs); "-" is stdout.
  std::optional<std::string> list_path;
};

// Monte Carlo over the operating envelope (issue 9, "It must show"): hops of
// 6-86 GHz, 0.2-1.8 m dishes at each end, 0.5-30 km, RSL readings of 1-100 Hz
// with noise, resolution, offset (and slope error when aa-sim has the key),
// and seven disturbance classes. Prints figures; exit 0 unless a run crashes.
int run_envelope_bench(const EnvelopeBenchOptions& options);

}  // namespace aa::bench
