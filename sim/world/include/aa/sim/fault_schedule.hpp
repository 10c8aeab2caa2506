#pragma once
// Random faults for campaigns and soak runs: a fault of a given type with its
// mode, axis and duration drawn, or a whole schedule of them.
#include <cstdint>
#include <random>
#include <vector>

#include "aa/sim/scenario.hpp"

namespace aa::sim {

// One fault of `type` at t_s: mode and axis uniform among those it takes;
// duration: a broken part (stall, encoder, relay) stays broken for
// broken_s, a limit switch 0.5-2 s, an RSL sensor 3 s, a brownout
// 0.05-1 s, an overrun 0.1-0.5 s (whole milliseconds).
Event random_fault(FaultType type, double t_s, double broken_s, std::mt19937_64& rng);

// count faults of random types at uniform times in [from_s, to_s), sorted by time.
std::vector<Event> random_fault_schedule(uint64_t seed, int count, double from_s, double to_s);

}  // namespace aa::sim
