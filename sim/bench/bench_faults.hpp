#pragma once
#include <cstdint>
#include <optional>
#include <string>

namespace aa::bench {

struct FaultBenchOptions {
  int runs = 100;                 // per fault kind, spread over the four phases
  uint64_t seed = 1;              // of the draws (phase, time, axis, mode, slip)
  double run_timeout_s = 60.0;    // wall time a run may take before it counts as hung
  std::optional<std::string> json_path;
};

// Every fault kind injected at random times while the firmware monitors,
// peaks, acquires or carries out a GOTO; each run in its own process, so a
// crash or a hang is caught and counted. Prints detection rate and latency
// against the documented bound (docs/faults.md), hard-stop contacts, hot
// switches and runs that did not reach the safe state.
int run_fault_bench(const FaultBenchOptions& options);

}  // namespace aa::bench
