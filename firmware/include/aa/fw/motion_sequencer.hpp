#pragma once
// The motion sequencer: a move of both joints as legs, one axis at a time
// (the one the relay has first, so a combined move switches it at most once),
// each leg handed to its axis servo once the relay has routed the bridge to
// it. It is the motion layer the alignment supervisor acts through
// (MotionPort), and the one operator GOTO/JOG/STOP commands start and stop.
#include <array>
#include <cstddef>
#include <cstdint>

#include "aa/fw/align_types.hpp"
#include "aa/fw/axis_servo.hpp"
#include "aa/fw/fault_monitor.hpp"
#include "aa/fw/fixed_point.hpp"
#include "aa/fw/relay_switch.hpp"
#include "aa/hal/status.hpp"

namespace aa::fw {

enum class Motion : uint8_t {
  idle,       // nothing to do
  switching,  // waiting for the relay to route the driver to the next leg's axis
  moving,     // the leg's servo is moving to its target
};

class MotionSequencer final : public MotionPort {
 public:
  MotionSequencer(AxisServo (&servos)[hal::kAxisCount], RelaySwitch& relay, const FaultMonitor& faults)
      : servos_(servos), relay_(relay), faults_(faults) {}
  MotionSequencer(const MotionSequencer&) = delete;
  MotionSequencer& operator=(const MotionSequencer&) = delete;

  // |target| of a move_to() from the supervisor, in mdeg (the commands' soft limit).
  void configure(int32_t soft_limit_mdeg) { soft_limit_mdeg_ = soft_limit_mdeg; }

  // Both joints to target_deg: a leg for each axis not there yet (within
  // half its in-position window), the connected one first.
  void start_goto(const Q16_16 (&target_deg)[hal::kAxisCount], Q16_16 rate_limit_dps = Q16_16{});
  // One axis to target_deg (a jog).
  void start_leg(hal::Axis axis, Q16_16 target_deg);
  // Every servo tick, before the servos: requests the leg's axis from the
  // relay, starts the leg once it is routed, moves on when it is in position.
  void run();
  // Safe state: every servo idle, the legs dropped, a switch whose coil has
  // not changed yet cancelled (the relay stays put; one in transfer
  // finishes, with the bridge coasting, rather than switching back).
  void halt();
  Motion motion() const { return motion_; }

  // MotionPort, for the alignment supervisor (stop_motion() is also the operator's STOP).
  bool move_to(const int32_t (&target_mdeg)[2], int32_t max_rate_mdeg_s) override;
  void stop_motion() override;
  bool moving() const override { return motion_ != Motion::idle; }
  bool settling() const override;
  int32_t angle_mdeg(hal::Axis axis) const override { return to_milli(servos_[hal::index(axis)].angle_deg()); }
  hal::Axis connected_axis() const override { return relay_.target(); }
  int32_t rate_to_stop_within_mdeg_s(hal::Axis axis, uint32_t time_ms) const override;
  // Any active fault stops the automatic alignment (docs/faults.md).
  bool fault() const override { return faults_.active() != 0; }

 private:
  struct Leg {
    hal::Axis axis;
    Q16_16 target_deg;
    Q16_16 rate_limit_dps;  // 0: the servo's own cap
  };

  AxisServo (&servos_)[hal::kAxisCount];
  RelaySwitch& relay_;
  const FaultMonitor& faults_;
  int32_t soft_limit_mdeg_ = 0;
  Motion motion_ = Motion::idle;
  std::array<Leg, hal::kAxisCount> legs_{};
  std::size_t leg_count_ = 0;
  std::size_t leg_index_ = 0;
};

}  // namespace aa::fw
