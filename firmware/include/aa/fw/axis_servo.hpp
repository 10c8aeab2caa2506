#pragma once
// Position servo of one joint: encoder counts to angle, a model observer of
// angle and rate, a near-time-optimal reference (Trajectory), model
// feed-forward plus a PID on the reference error, software limits, and an
// in-position state with a deadband, in which the drive is off so the loop
// cannot hunt around the target.
//
// The rate comes from the observer, not from differencing the encoder: at
// 0.0014 deg (horizontal) or 0.0079 deg (vertical) per count, a per-tick
// difference is mostly quantization. The observer runs the axis model with
// the voltage actually applied and corrects it with the encoder:
//   predict  angle += h rate;  rate += h (b u - a rate)
//   correct  e = counts angle - angle;  angle += l1 e;  rate += l2 e
// with l1 = 2 wo h, l2 = wo^2 h (both observer poles near -wo).
// So the PID runs as PI (with setpoint weight) on the observed angle, and the
// derivative action K Td (reference rate - observed rate) enters through its
// feed-forward input, together with the model voltage of the reference.
//
// Limit guard, whatever the gains: a joint heading for a soft limit faster
// than full reverse voltage could stop it there (one tick early, for the
// drive's delay) gets full reverse, and past the limit nothing pushes out.
// The guard's braking curve is the trajectory's (BrakingCurve), at the PID's
// output bound (the supply) instead of u_max: a move that follows its
// reference never trips it, a loop that overshoots does.
//
// Formats:
//   angles   Q16.16 deg (LSB 1.5e-5 deg, range +-32768 deg)
//   rates    Q16.16 deg/s
//   volts    Q16.16 V (the servo's output: the armature voltage it asks for)
// Encoder counts are int32 and only ever differenced (wrap-safe).
#include <cstdint>

#include "aa/fw/config_error.hpp"
#include "aa/fw/fixed_point.hpp"
#include "aa/fw/pid.hpp"
#include "aa/fw/trajectory.hpp"
#include "aa/hal/status.hpp"

namespace aa::fw {

// The encoder sits on the motor shaft: one load revolution is
// counts_per_motor_rev * gear_load_teeth / gear_motor_teeth counts.
struct EncoderScale {
  int32_t counts_per_motor_rev = 0;  // x4 quadrature counts per motor turn, 1 .. 2^24
  int32_t gear_motor_teeth = 0;      // 1 .. 10000
  int32_t gear_load_teeth = 0;       // 1 .. 10000
};

// angle [Q16.16 deg] = (counts + 1/2) * 360 * gear_motor_teeth /
// (counts_per_motor_rev * gear_load_teeth): the centre of the count, exact
// rational in 64 bits, rounded to nearest; saturates.
Q16_16 counts_to_deg(int32_t counts, const EncoderScale& scale);

struct ServoConfig {
  EncoderScale encoder;
  TrajectoryConfig trajectory;
  // Input deg, output V. The servo adds K Td x reference rate to the
  // feed-forward, so the derivative acts on the rate error, not on the rate.
  PidConfig pid;
  Q16_16 soft_limit_deg{};      // targets beyond +-this are rejected; the limit guard holds the joint inside it
  Q16_16 in_position_deg{};     // |target - angle| within this ...
  uint32_t in_position_ticks = 0;  // ... for this many ticks: in position, drive off
  Q16_16 deadband_deg{};        // while in position, the loop re-engages only beyond this (> in_position_deg)
  Q16_16 in_position_rate_dps{};  // and moved at most this rate over that time: a joint the relay leaves must be still
  int32_t observer_bandwidth_rad_s = 0;  // wo, 1 .. tick_hz / 10
};

enum class ServoState : uint8_t {
  idle,         // drive off, no target (after start-up or STOP)
  moving,       // following the reference
  settling,     // reference at the target, waiting for the angle to stay in the window
  in_position,  // drive off, angle within the deadband of the target
};

// What the servo computed in its last tick, for telemetry.
struct ServoTerms {
  Q16_16 reference_deg{};
  Q16_16 reference_rate_dps{};
  Q16_16 error_deg{};        // reference - angle
  Q16_16 feed_forward_v{};
  Q16_16 p_v{};
  Q16_16 i_v{};
  Q16_16 output_v{};
};

class AxisServo {
 public:
  hal::Status configure(const ServoConfig& config);
  // The rule config breaks first (field, reason, value, bound), or none.
  static ConfigError check_config(const ServoConfig& config);

  // Every tick, in this order:
  //   sense(counts)      the encoder's free-running counts: corrects the observer
  //   update(engaged)    returns the voltage the servo wants (0 when not engaged;
  //                      engaged: the driver is connected to this axis)
  //   applied(volts)     the voltage the bridge really put on this motor this
  //                      tick (0 when disconnected or braking): the observer's input
  void sense(int32_t encoder_counts);
  Q16_16 update(bool engaged);
  void applied(Q16_16 volts);

  // out_of_range if |target| > soft limit (nothing changes). rate_limit_dps:
  // this move's cruise-rate cap (0: the configured one).
  hal::Status move_to(Q16_16 target_deg, Q16_16 rate_limit_dps = Q16_16{});
  // Brakes along the reference to the nearest stopping point, then holds there.
  void stop();
  // Drive off now (a fault): idle, the caller brakes the bridge.
  void halt() { state_ = ServoState::idle; }
  // New gains; bumpless (the PID keeps its state). out_of_range, nothing
  // changed, if the PID refuses them or gains_refusal() has a reason.
  hal::Status set_pid(const PidConfig& pid);
  // Why these gains would make this axis's loop unstable, or nullptr. The
  // model loop (PI on the angle, K Td on the rate error) has the
  // characteristic polynomial s^3 + (a + b K Td) s^2 + b K s + b K / Ti,
  // stable iff (a + b K Td) Ti > 1 (Routh-Hurwitz); with integral action the
  // servo asks for twice that, a margin of 2 on the integral gain.
  AckReason gains_refusal(const PidConfig& pid) const;

  ServoState state() const { return state_; }
  bool in_position() const { return state_ == ServoState::in_position; }
  bool wants_drive() const { return state_ == ServoState::moving || state_ == ServoState::settling; }
  Q16_16 angle_deg() const { return from_wide<16>(angle_w_); }   // observed
  Q16_16 rate_dps() const { return from_wide<16>(rate_w_); }     // observed
  Q16_16 encoder_angle_deg() const { return encoder_deg_; }
  Q16_16 target_deg() const { return target_deg_; }
  const ServoTerms& terms() const { return terms_; }
  const ServoConfig& config() const { return config_; }
  // The observer's state in its own format (Q31.32 deg, deg/s), for tests.
  int64_t observed_angle_w() const { return angle_w_; }
  int64_t observed_rate_w() const { return rate_w_; }

 private:
  void engage();
#if AA_FW_HOST_ARITHMETIC
  void forget_prediction() { prediction_kept_ = false; }
#else
  void forget_prediction() {}
#endif
  Q16_16 guard_limits(Q16_16 angle, Q16_16 output) const;
  // The guard's braking curve: the axis model at the PID's output bound.
  static TrajectoryConfig guard_curve_config(const ServoConfig& config);

  ServoConfig config_{};
  Trajectory trajectory_;
  BrakingCurve guard_curve_;      // the axis model at the PID's output bound
  Q16_16 count_deg_{};            // one encoder count at the load
  Pid pid_;
  ServoState state_ = ServoState::idle;
  bool has_counts_ = false;
  int32_t last_counts_ = 0;
  int32_t position_counts_ = 0;   // counts from the joint zero: first reading, then wrap-safe differences
  Q16_16 encoder_deg_{};
  bool deg_stale_ = true;         // encoder_deg_ is not of position_counts_ at the configured scale
  int64_t angle_w_ = 0;           // observer state, Q31.32 deg
  int64_t rate_w_ = 0;            // observer state, Q31.32 deg/s
  Q1_31 observer_l1_{};           // 2 wo h
  Q16_16 observer_l2_{};          // wo^2 h, 1/s
  Q16_16 kd_v_per_dps_{};         // K Td
  Q16_16 target_deg_{};
  Q16_16 rate_limit_dps_{};       // this move's cap (0: the configured one), kept for a re-engage
  uint32_t in_window_ticks_ = 0;  // ticks inside the in-position window
  Q16_16 window_start_deg_{};     // angle when the window was entered
  bool was_engaged_ = false;
  ServoTerms terms_{};
#if AA_FW_HOST_ARITHMETIC
  // Host only: applied()'s last prediction and its inputs (see there).
  bool prediction_kept_ = false;
  Q16_16 kept_volts_{};
  int64_t kept_rate_w_ = 0;
  int64_t kept_angle_step_w_ = 0;
  int64_t kept_rate_step_w_ = 0;
#endif
};

}  // namespace aa::fw
