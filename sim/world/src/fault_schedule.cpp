#include "aa/sim/fault_schedule.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace aa::sim {
namespace {

constexpr std::array<FaultType, 7> kTypes = {FaultType::stall,      FaultType::encoder,  FaultType::limit_switch,
                                             FaultType::relay,      FaultType::rsl_sensor, FaultType::brownout,
                                             FaultType::overrun};

std::vector<FaultMode> modes_of(FaultType type) {
  switch (type) {
    case FaultType::encoder: return {FaultMode::frozen, FaultMode::jump, FaultMode::reversed};
    case FaultType::relay: return {FaultMode::welded, FaultMode::open};
    case FaultType::rsl_sensor: return {FaultMode::stuck, FaultMode::rail, FaultMode::silent};
    case FaultType::overrun: return {FaultMode::slow, FaultMode::hang};
    case FaultType::stall:
    case FaultType::limit_switch:
    case FaultType::brownout: break;
  }
  return {FaultMode::none};
}

// Whole milliseconds between lo_s and hi_s: the firmware stamps its events in ticks.
double ms_between(double lo_s, double hi_s, double u) { return std::round(1000.0 * (lo_s + (hi_s - lo_s) * u)) / 1000.0; }

}  // namespace

Event random_fault(FaultType type, double t_s, double broken_s, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::vector<FaultMode> modes = modes_of(type);
  Event e;
  e.kind = EventKind::fault;
  e.t_s = t_s;
  e.fault = type;
  e.mode = modes[std::min(modes.size() - 1, static_cast<std::size_t>(u(rng) * static_cast<double>(modes.size())))];
  const bool has_axis = type == FaultType::stall || type == FaultType::encoder || type == FaultType::limit_switch;
  e.axis = has_axis && u(rng) < 0.5 ? 1 : 0;
  switch (type) {
    case FaultType::limit_switch: e.duration_s = ms_between(0.5, 2.0, u(rng)); break;
    case FaultType::rsl_sensor: e.duration_s = 3.0; break;
    case FaultType::brownout: e.duration_s = ms_between(0.05, 1.0, u(rng)); break;
    case FaultType::overrun: e.duration_s = ms_between(0.1, 0.5, u(rng)); break;
    case FaultType::stall:
    case FaultType::encoder:
    case FaultType::relay: e.duration_s = broken_s; break;
  }
  return e;
}

std::vector<Event> random_fault_schedule(uint64_t seed, int count, double from_s, double to_s) {
  std::mt19937_64 rng(seed ^ 0x6a09e667f3bcc909ULL);  // own stream, apart from the noise and the gusts
  std::uniform_real_distribution<double> when(from_s, to_s);
  std::uniform_int_distribution<std::size_t> which(0, kTypes.size() - 1);
  std::vector<Event> events;
  for (int i = 0; i < count; ++i) {
    const double t_s = std::round(1000.0 * when(rng)) / 1000.0;
    const FaultType type = kTypes[which(rng)];
    events.push_back(random_fault(type, t_s, to_s - t_s, rng));
  }
  std::sort(events.begin(), events.end(), [](const Event& a, const Event& b) { return a.t_s < b.t_s; });
  return events;
}

}  // namespace aa::sim
