#pragma once
// Fakes the alignment tests share: a motion layer whose joints move at a
// finite rate, one at a time (NV storage is hal/testing's); an RSL reading fed as the
// ADC would give it.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "aa/fw/align_types.hpp"
#include "aa/fw/rsl_monitor.hpp"
#include "aa/hal_testing/fakes.hpp"

namespace aa::fw {

// Joints that move at a finite rate towards their targets, one at a time.
class FakeMotion final : public MotionPort {
 public:
  bool move_to(const int32_t (&target_mdeg)[2], int32_t /*max_rate_mdeg_s*/) override {
    if (fault_flag) return false;
    target[0] = target_mdeg[0];
    target[1] = target_mdeg[1];
    return true;
  }
  // Stops where the joints are, or brake_overshoot_mdeg further on towards
  // their targets (a braking axis does not stop dead).
  void stop_motion() override {
    for (int a = 0; a < 2; ++a) {
      const double ahead = std::clamp(target[a] - q[a], -brake_overshoot_mdeg, brake_overshoot_mdeg);
      target[a] = static_cast<int32_t>(std::lround(q[a] + ahead));
    }
  }
  bool settling() const override { return false; }
  bool moving() const override { return std::abs(q[0] - target[0]) > 0.5 || std::abs(q[1] - target[1]) > 0.5; }
  int32_t angle_mdeg(hal::Axis axis) const override { return static_cast<int32_t>(std::lround(q[hal::index(axis)])); }
  hal::Axis connected_axis() const override { return connected; }
  int32_t rate_to_stop_within_mdeg_s(hal::Axis, uint32_t time_ms) const override {
    return static_cast<int32_t>(time_ms * 10);  // 10 deg/s^2, near the real horizontal axis
  }
  bool fault() const override { return fault_flag; }

  // One 10 ms tick: 3 deg/s horizontal, 1.5 deg/s vertical (about what short
  // moves average on the real axes), the first axis
  // not at its target first.
  void step() {
    const double rate_mdeg[2] = {30.0, 15.0};
    for (int a = 0; a < 2; ++a) {
      const int other = 1 - a;
      if (std::abs(q[a] - target[a]) <= 0.5) continue;
      if (std::abs(q[other] - target[other]) > 0.5 && connected != static_cast<hal::Axis>(a)) continue;
      connected = static_cast<hal::Axis>(a);
      const double step = std::clamp(target[a] - q[a], -rate_mdeg[a], rate_mdeg[a]);
      q[a] += step;
      travel_mdeg += std::abs(step);
      break;
    }
  }

  double q[2] = {0.0, 0.0};
  int32_t target[2] = {0, 0};
  hal::Axis connected = hal::Axis::q1;
  bool fault_flag = false;
  double travel_mdeg = 0.0;
  double brake_overshoot_mdeg = 0.0;
};

// The RSL monitor as the alignment tests configure it: the plan at
// expected_dbm, the alarm at margin below it.
inline RslMonitor::Config fake_rsl_config(double expected_dbm, int32_t alarm_margin_cdb, int32_t hysteresis_cdb) {
  RslMonitor::Config rc;
  rc.expected_rsl_cdbm = static_cast<int32_t>(expected_dbm * 100);
  rc.alarm_margin_cdb = alarm_margin_cdb;
  rc.hysteresis_cdb = hysteresis_cdb;
  return rc;
}

// One reading of dbm, converted to the ADC code the default mapping gives.
inline void feed_rsl(RslMonitor& rsl, double dbm, uint32_t seq) {
  const double code = (dbm * 100.0 - hal::kRslAdcMinCdbm) * hal::kRslAdcCodeMax / hal::kRslAdcSpanCdbm;
  rsl.update({static_cast<uint16_t>(std::lround(std::clamp(code, 0.0, 4095.0))), seq}, hal::Status::ok);
}

}  // namespace aa::fw
