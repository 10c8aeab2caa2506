#include "aa/fw/axis_servo.hpp"

#include <algorithm>

namespace aa::fw {
namespace {

// round(wide / tick_hz): on the host without sat_div_shifted's general
// cases (the same quotient, tick_hz > 0 by check_config); the image keeps it.
int64_t per_tick(int64_t wide, uint32_t tick_hz) {
#if AA_FW_HOST_ARITHMETIC
  return div_round_u32(wide, tick_hz);
#else
  return sat_div_shifted(wide, tick_hz, 0);
#endif
}

// The PID runs as PI: its derivative is taken from the observer (see the header).
PidConfig pi_of(PidConfig pid) {
  pid.derivative_time_us = 0;
  pid.derivative_filter_time_us = 0;
  return pid;
}

}  // namespace

TrajectoryConfig AxisServo::guard_curve_config(const ServoConfig& config) {
  TrajectoryConfig curve = config.trajectory;
  curve.u_max_v = std::min(config.pid.output_max, -config.pid.output_min);
  curve.rate_limit_dps = Q16_16{};
  return curve;
}

Q16_16 counts_to_deg(int32_t counts, const EncoderScale& scale) {
  // A count stands for the whole interval up to the next edge: its centre
  // (counts + 1/2) is the unbiased angle, half a count closer than the edge.
  const int64_t numerator = (2 * int64_t{counts} + 1) * 360 * scale.gear_motor_teeth;
  const int64_t denominator = 2 * int64_t{scale.counts_per_motor_rev} * scale.gear_load_teeth;
  return Q16_16::from_ratio(numerator, denominator);
}

ConfigError AxisServo::check_config(const ServoConfig& config) {
  const Q16_16 zero{};
  const auto max_bandwidth = static_cast<int32_t>(config.trajectory.tick_hz / 10);
  // The bounds keep counts_to_deg's 64-bit products in range.
  const ConfigError own = ConfigCheck{}
      .range(ConfigField::encoder_counts_per_motor_rev, config.encoder.counts_per_motor_rev, 1, 1 << 24)
      .range(ConfigField::encoder_gear_motor_teeth, config.encoder.gear_motor_teeth, 1, 10000)
      .range(ConfigField::encoder_gear_load_teeth, config.encoder.gear_load_teeth, 1, 10000)
      .refuse_if(config.soft_limit_deg <= zero, ConfigField::soft_limit_deg, ConfigWhy::must_be_positive)
      .refuse_if(config.in_position_deg <= zero, ConfigField::in_position_deg, ConfigWhy::must_be_positive)
      .refuse_if(config.deadband_deg < config.in_position_deg, ConfigField::deadband_deg, ConfigWhy::deadband_below_in_position)
      .refuse_if(config.in_position_rate_dps <= zero, ConfigField::in_position_rate_dps, ConfigWhy::must_be_positive)
      .range(ConfigField::observer_bandwidth_rad_s, config.observer_bandwidth_rad_s, 1, max_bandwidth)
      .refuse_if(config.pid.derivative_time_us < 0, ConfigField::pid_derivative_time_us, ConfigWhy::must_not_be_negative)
      .error();
  if (!own.ok()) return own;
  // Whether the parts take it, without building them.
  return ConfigCheck{}
      .refuse_if(!Trajectory::accepts(config.trajectory), ConfigField::trajectory, ConfigWhy::refused_by_trajectory)
      .refuse_if(!Pid::accepts(pi_of(config.pid)), ConfigField::pid, ConfigWhy::refused_by_pid)
      .refuse_if(!Trajectory::accepts(guard_curve_config(config)), ConfigField::pid_output_min, ConfigWhy::output_limits_straddle_zero)
      .error();
}

hal::Status AxisServo::configure(const ServoConfig& config) {
  if (!check_config(config).ok()) return hal::Status::out_of_range;
  // Checked, so neither configure() can fail, and the reset below leaves
  // nothing of the old reference.
  Pid pid;
  trajectory_.configure(config.trajectory);
  pid.configure(pi_of(config.pid));
  const TrajectoryConfig guard = guard_curve_config(config);
  guard_curve_.configure(guard.model, guard.u_max_v, guard.tick_hz);
  count_deg_ = counts_to_deg(1, config.encoder) - counts_to_deg(0, config.encoder);
  config_ = config;
  deg_stale_ = true;
  forget_prediction();
  pid_ = pid;
  kd_v_per_dps_ = config.pid.gain * Q16_16::from_ratio(config.pid.derivative_time_us, 1000000);
  const int64_t wo = config.observer_bandwidth_rad_s;
  const auto hz = static_cast<int64_t>(config.trajectory.tick_hz);
  observer_l1_ = Q1_31::from_ratio(2 * wo, hz);
  observer_l2_ = Q16_16::from_ratio(wo * wo, hz);
  trajectory_.reset(angle_deg());
  state_ = ServoState::idle;
  return hal::Status::ok;
}

void AxisServo::sense(int32_t encoder_counts) {
  const int32_t counts_before = position_counts_;
  if (has_counts_) {
    // The counter wraps modulo 2^32 like the hardware's: difference in unsigned.
    const auto delta = static_cast<int32_t>(static_cast<uint32_t>(encoder_counts) - static_cast<uint32_t>(last_counts_));
    position_counts_ = sat_add(position_counts_, delta);
  } else {
    position_counts_ = encoder_counts;  // the counter's zero is the joint's zero (set when homed)
  }
  last_counts_ = encoder_counts;
  // A shaft at rest reads the same counts tick after tick: the conversion (a
  // 64-bit division) only when they, or the encoder's scale, changed.
  if (deg_stale_ || !has_counts_ || position_counts_ != counts_before) {
    encoder_deg_ = counts_to_deg(position_counts_, config_.encoder);
    deg_stale_ = false;
  }
  if (!has_counts_) {
    angle_w_ = to_wide(encoder_deg_);  // first reading: start the observer on it, at rest
    rate_w_ = 0;
    has_counts_ = true;
    return;
  }
  const int64_t error_w = sat_sub64(to_wide(encoder_deg_), angle_w_);
  angle_w_ = sat_add64(angle_w_, sat_mul_wide<31>(error_w, observer_l1_.raw()));
  rate_w_ = sat_add64(rate_w_, sat_mul_wide<16>(error_w, observer_l2_.raw()));
}

void AxisServo::applied(Q16_16 volts) {
  const AxisModel& m = config_.trajectory.model;
  const uint32_t hz = config_.trajectory.tick_hz;
#if AA_FW_HOST_ARITHMETIC
  // Host only (issue 14): the two steps below are a function of the voltage
  // and the rate alone (the model and the tick rate change only in
  // configure() and set_pid(), which forget them). At rest they repeat tick
  // after tick: a disconnected axis gets 0 V, and its rate, too small to
  // move the angle or itself by a rounded step, stays. The same arithmetic
  // as the image's, which computes them every tick (ctest
  // firmware.AxisServo.TheHostsKeptPredictionIsTheImagesArithmetic).
  if (!prediction_kept_ || volts != kept_volts_ || rate_w_ != kept_rate_w_) {
    kept_angle_step_w_ = per_tick(rate_w_, hz);
    kept_rate_step_w_ = per_tick(sat_sub64(int64_t{volts.raw()} * m.gain_dps2_per_v.raw(),
                                           sat_mul_wide<16>(rate_w_, m.pole_a_per_s.raw())),
                                 hz);
    kept_volts_ = volts;
    kept_rate_w_ = rate_w_;
    prediction_kept_ = true;
  }
  angle_w_ = sat_add64(angle_w_, kept_angle_step_w_);
  rate_w_ = sat_add64(rate_w_, kept_rate_step_w_);
#else
  // sat_mul_wide<16>(to_wide(volts), b) is exactly volts.raw() b: to_wide()
  // shifts by the 16 bits the product drops, and |.| <= 2^62 saturates nothing.
  const int64_t accel_w = sat_sub64(int64_t{volts.raw()} * m.gain_dps2_per_v.raw(),
                                    sat_mul_wide<16>(rate_w_, m.pole_a_per_s.raw()));
  angle_w_ = sat_add64(angle_w_, per_tick(rate_w_, hz));
  rate_w_ = sat_add64(rate_w_, per_tick(accel_w, hz));
#endif
}

hal::Status AxisServo::move_to(Q16_16 target_deg, Q16_16 rate_limit_dps) {
  if (abs(target_deg) > config_.soft_limit_deg) return hal::Status::out_of_range;
  target_deg_ = target_deg;
  rate_limit_dps_ = rate_limit_dps;
  if (state_ == ServoState::idle || state_ == ServoState::in_position) engage();
  trajectory_.set_target(target_deg, rate_limit_dps);
  state_ = ServoState::moving;
  in_window_ticks_ = 0;
  return hal::Status::ok;
}

void AxisServo::stop() {
  if (state_ == ServoState::moving || state_ == ServoState::settling) {
    target_deg_ = trajectory_.stop();
    state_ = ServoState::moving;
  } else {
    state_ = ServoState::idle;
  }
}

AckReason AxisServo::gains_refusal(const PidConfig& pid) const {
  if (pid.integral_time_us <= 0) return AckReason::none;  // PD: stable for any K > 0
  const AxisModel& m = config_.trajectory.model;
  constexpr int64_t kUsPerS = 1000000;
  // Q16.16 1/s^2, then 1/s, saturated to int32 so that the last product fits
  // 64 bits (|bK| < 2^31 LSB, Td, Ti < 2^31 us).
  const int64_t bk_q16 = (m.gain_dps2_per_v * pid.gain).raw();
  const int64_t damping_q16 = sat_i32(int64_t{m.pole_a_per_s.raw()} + bk_q16 * pid.derivative_time_us / kUsPerS);
  const int64_t margin_q16 = damping_q16 * pid.integral_time_us / kUsPerS;  // (a + b K Td) Ti
  if (margin_q16 < 2 * 65536) return AckReason::gains_unstable;
  return AckReason::none;
}

hal::Status AxisServo::set_pid(const PidConfig& pid) {
  ServoConfig next = config_;
  next.pid = pid;
  PidConfig pi = pid;
  pi.derivative_time_us = 0;
  pi.derivative_filter_time_us = 0;
  // The guard's curve is checked first and set up once the PID took the
  // gains: a few hundred instructions (BrakingCurve), within the command's tick.
  const TrajectoryConfig guard_config = guard_curve_config(next);
  if (pid.derivative_time_us < 0 || gains_refusal(pid) != AckReason::none || !Trajectory::accepts(guard_config) ||
      pid_.configure(pi) != hal::Status::ok) {
    return hal::Status::out_of_range;
  }
  guard_curve_.configure(guard_config.model, guard_config.u_max_v, guard_config.tick_hz);
  config_ = next;
  forget_prediction();
  kd_v_per_dps_ = pid.gain * Q16_16::from_ratio(pid.derivative_time_us, 1000000);
  return hal::Status::ok;
}

void AxisServo::engage() {
  // Start the reference where the joint is, at rest: no step for the PID.
  trajectory_.reset(angle_deg());
  trajectory_.set_target(target_deg_, rate_limit_dps_);
  pid_.reset();
}

// See the header: full reverse when the joint could not otherwise stop inside
// the soft limit it heads for; never a push outwards past it.
Q16_16 AxisServo::guard_limits(Q16_16 angle, Q16_16 output) const {
  const Q16_16 zero{};
  const Q16_16 rate = rate_dps();
  const bool outwards_high = rate > zero;
  const Q16_16 speed = outwards_high ? rate : -rate;
  // The observed angle may trail the joint by an encoder count; the output
  // takes effect a tick later and the rate is known a tick late: two ticks.
  const Q16_16 room = config_.soft_limit_deg - (outwards_high ? angle : -angle) - count_deg_;
  const Q16_16 room_next = room - speed * Q16_16::from_int(2) / Q16_16::from_int(static_cast<int32_t>(config_.trajectory.tick_hz));
  if (speed > zero && (room_next <= zero || speed > guard_curve_.braking_rate_dps(room_next))) {
    return outwards_high ? config_.pid.output_min : config_.pid.output_max;
  }
  if ((angle >= config_.soft_limit_deg && output > zero) || (angle <= -config_.soft_limit_deg && output < zero)) return zero;
  return output;
}

Q16_16 AxisServo::update(bool engaged) {
  const Q16_16 angle = angle_deg();
  // Pushed out of the deadband (a slipping gear), or coasting on past a soft
  // limit by more than a count (the guard acts only while engaged): correct, once.
  const bool past_limit = abs(angle) > config_.soft_limit_deg + count_deg_;
  if (state_ == ServoState::in_position && (abs(target_deg_ - angle) > config_.deadband_deg || past_limit)) {
    rate_limit_dps_ = Q16_16{};  // a correction, at the servo's own pace
    engage();
    state_ = ServoState::moving;
  }
  if (!engaged || !wants_drive()) {
    was_engaged_ = false;
    terms_ = ServoTerms{trajectory_.position_deg(), Q16_16{}, target_deg_ - angle, Q16_16{}, Q16_16{}, Q16_16{}, Q16_16{}};
    return Q16_16{};
  }
  if (!was_engaged_) engage();
  was_engaged_ = true;

  // The reference state for now, then the model voltage that takes it to the
  // next tick: that voltage is what the plant must get during this tick.
  const Q16_16 reference = trajectory_.position_deg();
  const Q16_16 reference_rate = trajectory_.rate_dps();
  trajectory_.update();
  const Q16_16 error = target_deg_ - angle;
  const Q16_16 feed_forward = trajectory_.drive_v() + kd_v_per_dps_ * (reference_rate - rate_dps());
  Q16_16 output = pid_.step(reference, angle, feed_forward);

  output = guard_limits(angle, output);

  if (trajectory_.done()) {
    // In position: inside the window for in_position_ticks, and moved no more
    // than in_position_rate over that time. On the target the loop cycles
    // around the encoder's last count, so the rate is judged over the whole
    // window rather than from one tick's estimate.
    state_ = ServoState::settling;
    if (abs(error) > config_.in_position_deg) in_window_ticks_ = 0;
    if (in_window_ticks_ == 0) window_start_deg_ = angle;
    ++in_window_ticks_;
    const Q16_16 allowed_deg = config_.in_position_rate_dps * Q16_16::from_ratio(config_.in_position_ticks, config_.trajectory.tick_hz);
    if (in_window_ticks_ > config_.in_position_ticks && abs(angle - window_start_deg_) > allowed_deg) in_window_ticks_ = 0;
    if (in_window_ticks_ > config_.in_position_ticks) {
      state_ = ServoState::in_position;
      output = Q16_16{};
    }
  }
  terms_ = ServoTerms{reference, reference_rate, reference - angle, feed_forward,
                      config_.pid.gain * (reference - angle), pid_.integral(), output};
  return output;
}

}  // namespace aa::fw
