#include "aa/fw/motion_sequencer.hpp"

#include <algorithm>

namespace aa::fw {

void MotionSequencer::run() {
  if (motion_ == Motion::idle) return;
  const Leg& leg = legs_[leg_index_];
  AxisServo& servo = servos_[hal::index(leg.axis)];
  if (motion_ == Motion::switching) {
    relay_.request(leg.axis);
    if (relay_.ready() && relay_.selected() == leg.axis) {
      // Validated when the command was accepted; a refusal here ends the motion rather than hanging it.
      motion_ = servo.move_to(leg.target_deg, leg.rate_limit_dps) == hal::Status::ok ? Motion::moving : Motion::idle;
    }
    return;
  }
  if (!servo.in_position()) return;
  ++leg_index_;
  motion_ = leg_index_ < leg_count_ ? Motion::switching : Motion::idle;
}

void MotionSequencer::halt() {
  for (AxisServo& servo : servos_) servo.halt();
  motion_ = Motion::idle;
  leg_count_ = 0;
  leg_index_ = 0;
  if (relay_.state() != RelaySwitch::State::transferring) relay_.request(relay_.selected());
}

void MotionSequencer::start_goto(const Q16_16 (&target_deg)[hal::kAxisCount], Q16_16 rate_limit_dps) {
  // Connected axis first: a combined move switches the relay at most once.
  leg_count_ = 0;
  leg_index_ = 0;
  for (const hal::Axis axis : {relay_.target(), hal::other_axis(relay_.target())}) {
    const AxisServo& servo = servos_[hal::index(axis)];
    const Q16_16 target = target_deg[hal::index(axis)];
    const bool already_there = servo.in_position() && servo.target_deg() == target;
    // A servo still braking or settling (a stopped sweep) is never skipped,
    // however near the target: unattended it would coast on, and the relay
    // must leave a joint only at rest (in_position_rate_dps).
    const bool at_rest = servo.state() == ServoState::in_position || servo.state() == ServoState::idle;
    if (!already_there && (!at_rest || abs(target - servo.angle_deg()) > servo.config().in_position_deg / Q16_16::from_int(2))) {
      legs_[leg_count_++] = {axis, target, rate_limit_dps};
    }
  }
  motion_ = leg_count_ > 0 ? Motion::switching : Motion::idle;
}

void MotionSequencer::start_leg(hal::Axis axis, Q16_16 target_deg) {
  legs_[0] = {axis, target_deg, Q16_16{}};
  leg_count_ = 1;
  leg_index_ = 0;
  motion_ = Motion::switching;
}

void MotionSequencer::stop_motion() {
  AxisServo& servo = servos_[hal::index(legs_[leg_index_].axis)];
  if (motion_ == Motion::moving && servo.wants_drive()) {
    servo.stop();
    leg_count_ = leg_index_ + 1;  // finish braking on this leg, drop the rest
  } else {
    motion_ = Motion::idle;
  }
}

bool MotionSequencer::move_to(const int32_t (&target_mdeg)[2], int32_t max_rate_mdeg_s) {
  if (fault()) return false;
  Q16_16 target[hal::kAxisCount];
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
    if (target_mdeg[i] < -soft_limit_mdeg_ || target_mdeg[i] > soft_limit_mdeg_) return false;
    target[i] = Q16_16::from_ratio(target_mdeg[i], 1000);
  }
  start_goto(target, Q16_16::from_ratio(std::max<int32_t>(max_rate_mdeg_s, 0), 1000));
  return true;
}

bool MotionSequencer::settling() const {
  return motion_ == Motion::moving && leg_index_ + 1 == leg_count_ &&
         servos_[hal::index(legs_[leg_index_].axis)].state() == ServoState::settling;
}

int32_t MotionSequencer::rate_to_stop_within_mdeg_s(hal::Axis axis, uint32_t time_ms) const {
  // Braking at u_max decelerates by at least b u_max (the damping only helps):
  // v = b u_max t. Q16.16 deg/s^2 x V x ms -> mdeg/s, saturated.
  const TrajectoryConfig& t = servos_[hal::index(axis)].config().trajectory;
  const int64_t decel_q16 = sat_mul_wide<16>(int64_t{t.model.gain_dps2_per_v.raw()}, t.u_max_v.raw());
  return sat_i32(rshift_round(decel_q16 * time_ms, 16));
}

}  // namespace aa::fw
