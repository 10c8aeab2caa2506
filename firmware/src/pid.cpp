#include "aa/fw/pid.hpp"

#include <algorithm>

namespace aa::fw {
namespace {

bool valid(const PidConfig& c) {
  return c.sample_period_us > 0 && c.integral_time_us >= 0 && c.derivative_time_us >= 0 &&
         c.derivative_filter_time_us >= 0 && c.tracking_time_us >= 0 && c.output_min <= c.output_max;
}

PidCoefficients coefficients_for(const PidConfig& c) {
  const int64_t h_us = c.sample_period_us;
  const int64_t filter_plus_h_us = int64_t{c.derivative_filter_time_us} + h_us;
  PidCoefficients k;
  k.ad = Q1_31::from_ratio(c.derivative_filter_time_us, filter_plus_h_us);
  // K raw (|.| <= 2^31) times a time (< 2^31 us) stays below 2^62; shifting
  // the Q16.16 quotient by 16 more bits gives Q31.32.
  k.bd_q32 = sat_div_shifted(int64_t{c.gain.raw()} * c.derivative_time_us, filter_plus_h_us, 16);
  if (c.integral_time_us > 0) {
    k.bi_q32 = sat_div_shifted(int64_t{c.gain.raw()} * h_us, c.integral_time_us, 16);
    // Saturates at 1 - 2^-31 for Tt <= h.
    if (c.tracking_time_us > 0) k.br = Q1_31::from_ratio(h_us, c.tracking_time_us);
  }
  return k;
}

// K (b r - y) in Q31.32. b r is a Q16.16 x Q16.16 product, exactly Q31.32 with
// |.| <= 2^62, and y in Q31.32 is below 2^47: the difference cannot overflow,
// and the product with K is the only rounding.
int64_t proportional_q32(const PidConfig& c, Q16_16 setpoint, Q16_16 measurement) {
  const int64_t weighted_error_q32 = int64_t{c.setpoint_weight.raw()} * setpoint.raw() - to_wide(measurement);
  return sat_mul_wide<16>(weighted_error_q32, c.gain.raw());
}

}  // namespace

bool Pid::accepts(const PidConfig& config) { return valid(config); }

hal::Status Pid::configure(const PidConfig& config) {
  if (!valid(config)) return hal::Status::out_of_range;
  if (has_last_sample_) {
    integral_q32_ = sat_add64(integral_q32_, sat_sub64(proportional_q32(config_, last_setpoint_, last_measurement_),
                                                       proportional_q32(config, last_setpoint_, last_measurement_)));
  }
  config_ = config;
  coefficients_ = coefficients_for(config);
  integral_q32_ = std::clamp(integral_q32_, to_wide(config.output_min), to_wide(config.output_max));
  return hal::Status::ok;
}

Q16_16 Pid::step(Q16_16 setpoint, Q16_16 measurement, Q16_16 feed_forward) {
  if (!has_last_sample_) {
    last_measurement_ = measurement;
    has_last_sample_ = true;
  }
  const int64_t umin_q32 = to_wide(config_.output_min);
  const int64_t umax_q32 = to_wide(config_.output_max);

  const int64_t p_q32 = proportional_q32(config_, setpoint, measurement);
  const int32_t dy_raw = sat_sub(measurement.raw(), last_measurement_.raw());
  derivative_q32_ = clamp_wide<16>(sat_sub64(sat_mul_wide<31>(derivative_q32_, coefficients_.ad.raw()),
                                             sat_mul_wide<16>(coefficients_.bd_q32, dy_raw)));
  const int64_t v_without_i_q32 = sat_add64(sat_add64(p_q32, derivative_q32_), to_wide(feed_forward));
  const int64_t v_q32 = sat_add64(v_without_i_q32, integral_q32_);

  int64_t u_q32 = 0;
  if (mode_ == PidMode::manual) {
    u_q32 = std::clamp(to_wide(manual_output_), umin_q32, umax_q32);
    // v equals u at this sample: returning to automatic does not bump.
    integral_q32_ = sat_sub64(u_q32, v_without_i_q32);
  } else {
    u_q32 = std::clamp(v_q32, umin_q32, umax_q32);
    const int32_t error_raw = sat_sub(setpoint.raw(), measurement.raw());
    const int64_t integral_step_q32 = sat_mul_wide<16>(coefficients_.bi_q32, error_raw);
    const int64_t tracking_q32 = sat_mul_wide<31>(sat_sub64(u_q32, v_q32), coefficients_.br.raw());
    integral_q32_ = sat_add64(integral_q32_, sat_add64(integral_step_q32, tracking_q32));
  }
  integral_q32_ = std::clamp(integral_q32_, umin_q32, umax_q32);

  last_setpoint_ = setpoint;
  last_measurement_ = measurement;
  output_ = from_wide<16>(u_q32);  // umin, umax are Q16.16: rounding stays inside
  return output_;
}

void Pid::set_mode(PidMode mode) {
  if (mode == PidMode::manual && mode_ == PidMode::automatic) manual_output_ = output_;
  mode_ = mode;
}

void Pid::reset() {
  has_last_sample_ = false;
  last_setpoint_ = Q16_16{};
  last_measurement_ = Q16_16{};
  output_ = Q16_16{};
  derivative_q32_ = 0;
  integral_q32_ = std::clamp(int64_t{0}, to_wide(config_.output_min), to_wide(config_.output_max));
}

// Instantiated here so that the firmware warning flags (-Wconversion, ...)
// check the template; tests and tools build without them.
template class VelocityPid<16>;
template class VelocityPid<31>;

}  // namespace aa::fw
