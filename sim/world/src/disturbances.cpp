#include "aa/sim/disturbances.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace aa::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

// Fraction of the way through [start, start + duration], clamped to 0..1.
double progress(double t_s, double start_s, double duration_s) {
  return std::clamp((t_s - start_s) / duration_s, 0.0, 1.0);
}

}  // namespace

Disturbances::Disturbances(const std::vector<Event>& events, uint64_t seed) : events_(events) {
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);  // own stream: adding noise elsewhere keeps gusts
  for (const auto& e : events_) {
    if (e.kind != EventKind::wind || e.gust_rate_per_min <= 0.0 || e.gust_amplitude_deg <= 0.0) continue;
    std::exponential_distribution<double> gap_s(e.gust_rate_per_min / 60.0);
    std::uniform_real_distribution<double> strength(0.5, 1.0);
    std::normal_distribution<double> spread_rad(0.0, 20.0 * kDegToRad);  // gusts vary around the mean wind
    for (double t = e.t_s + gap_s(rng); t < e.t_s + e.duration_s; t += gap_s(rng)) {
      gusts_.push_back({t, e.gust_duration_s, e.gust_amplitude_deg * strength(rng),
                        e.direction_deg * kDegToRad + spread_rad(rng)});
      longest_gust_s_ = std::max(longest_gust_s_, e.gust_duration_s);
    }
  }
  std::sort(gusts_.begin(), gusts_.end(), [](const Gust& a, const Gust& b) { return a.start_s < b.start_s; });
}

BaseRotation Disturbances::base_rotation_at(double t_s) const {
  BaseRotation r;
  for (const auto& e : events_) {
    if (t_s < e.t_s) continue;
    switch (e.kind) {
      case EventKind::slip:
        r.az_deg += e.az_deg;
        r.el_deg += e.el_deg;
        break;
      case EventKind::drift: {
        const double elapsed_s = std::min(t_s - e.t_s, e.duration_s);
        r.az_deg += e.az_dps * elapsed_s;
        r.el_deg += e.el_dps * elapsed_s;
        break;
      }
      case EventKind::wind: {
        if (t_s > e.t_s + e.duration_s) break;
        const double sway_deg = e.amplitude_deg * std::sin(2.0 * std::numbers::pi * e.frequency_hz * (t_s - e.t_s));
        r.az_deg += sway_deg * std::cos(e.direction_deg * kDegToRad);
        r.el_deg += sway_deg * std::sin(e.direction_deg * kDegToRad);
        break;
      }
      case EventKind::rain:
      case EventKind::power_loss:
      case EventKind::fault:
      case EventKind::far_slip:
        break;
    }
  }
  // Only gusts that started within the longest gust's length can be active.
  const auto first = std::lower_bound(gusts_.begin(), gusts_.end(), t_s - longest_gust_s_,
                                      [](const Gust& g, double t) { return g.start_s < t; });
  for (auto it = first; it != gusts_.end() && it->start_s <= t_s; ++it) {
    const Gust& g = *it;
    if (t_s > g.start_s + g.duration_s) continue;
    const double shape = 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * (t_s - g.start_s) / g.duration_s));
    r.az_deg += g.amplitude_deg * shape * std::cos(g.direction_rad);
    r.el_deg += g.amplitude_deg * shape * std::sin(g.direction_rad);
  }
  return r;
}

BaseRotation Disturbances::far_rotation_at(double t_s) const {
  BaseRotation r;
  for (const auto& e : events_) {
    if (e.kind != EventKind::far_slip || t_s < e.t_s) continue;
    r.az_deg += e.az_deg;
    r.el_deg += e.el_deg;
  }
  return r;
}

double Disturbances::rain_rate_mm_h_at(double t_s) const {
  double rate = 0.0;
  for (const auto& e : events_) {
    if (e.kind != EventKind::rain || t_s < e.t_s || t_s > e.t_s + e.duration_s) continue;
    const double ramp_s = std::min(e.ramp_s, 0.5 * e.duration_s);
    double level = 1.0;
    if (ramp_s > 0.0) {
      level = std::min(progress(t_s, e.t_s, ramp_s), 1.0 - progress(t_s, e.t_s + e.duration_s - ramp_s, ramp_s));
    }
    rate += e.rate_mm_h * level;
  }
  return rate;
}

}  // namespace aa::sim
