#pragma once
// What the world does to the mount and the path over time, from the scenario's
// events: base rotation (slip, drift, wind sway and gusts) and rain rate.
// Deterministic for a seed: gust times are drawn once, at construction.
#include <cstdint>
#include <vector>

#include "aa/sim/scenario.hpp"

namespace aa::sim {

// A rotation of a dish's support: our base, or the far end's dish.
struct BaseRotation {
  double az_deg = 0.0;  // about the vertical
  double el_deg = 0.0;  // about the horizontal
};

class Disturbances {
 public:
  Disturbances(const std::vector<Event>& events, uint64_t seed);

  BaseRotation base_rotation_at(double t_s) const;
  // How far the far_slip events have turned the far-end dish by t_s (sum of steps).
  BaseRotation far_rotation_at(double t_s) const;
  double rain_rate_mm_h_at(double t_s) const;

 private:
  struct Gust {
    double start_s;
    double duration_s;
    double amplitude_deg;
    double direction_rad;
  };
  std::vector<Event> events_;
  std::vector<Gust> gusts_;  // sorted by start
  double longest_gust_s_ = 0.0;
};

}  // namespace aa::sim
