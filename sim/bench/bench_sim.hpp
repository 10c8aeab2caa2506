#pragma once
#include <optional>
#include <string>

namespace aa::bench {

struct SimBenchOptions {
  double simulated_s = 600.0;
  int repeats = 5;
  std::optional<std::string> json_path;
};

// Steps the default scenario's world at 1 kHz and prints its speed, with its
// own events, with 10^5 slips added (the cost of a long event list), and with
// the firmware in the loop.
int run_sim_bench(const SimBenchOptions& options);

}  // namespace aa::bench
