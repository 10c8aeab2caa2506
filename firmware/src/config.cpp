#include "aa/fw/config.hpp"

#include <algorithm>

#include "aa/fw/isqrt.hpp"

namespace aa::fw {
namespace {

constexpr int32_t kUsPerS = 1000000;

// The integrator's tracking time Tt ~ sqrt(Ti Td) (Astrom & Hagglund);
// integer square root of a product of microseconds.
constexpr int32_t tracking_time_us(int32_t ti_us, int32_t td_us) {
  return static_cast<int32_t>(isqrt(static_cast<uint64_t>(ti_us) * static_cast<uint64_t>(td_us)));
}

constexpr PidConfig pid_for(const AxisModel& model, int32_t wn_mrad_s, int32_t zeta_milli, int32_t ti_ms, Q16_16 supply_v) {
  const Q16_16 wn = Q16_16::from_ratio(wn_mrad_s, 1000);
  const Q16_16 two_zeta_wn = Q16_16::from_ratio(int64_t{2} * zeta_milli * wn_mrad_s, 1000000);
  PidConfig pid;
  pid.gain = wn * wn / model.gain_dps2_per_v;
  // A plant already more damped than the target (a > 2 zeta wn) gets no
  // derivative action rather than a negative one, which the servo refuses.
  const Q16_16 kd = std::max((two_zeta_wn - model.pole_a_per_s) / model.gain_dps2_per_v, Q16_16{});
  pid.derivative_time_us = (kd / pid.gain * Q16_16::from_int(1000)).to_int() * 1000;
  pid.derivative_filter_time_us = pid.derivative_time_us / 20;  // N = 20
  pid.integral_time_us = ti_ms * 1000;
  pid.tracking_time_us = tracking_time_us(pid.integral_time_us, pid.derivative_time_us);
  pid.sample_period_us = kUsPerS / static_cast<int32_t>(kTickHz);
  pid.setpoint_weight = Q16_16::from_int(1);
  pid.output_min = -supply_v;
  pid.output_max = supply_v;
  return pid;
}

constexpr ServoConfig servo_defaults(AxisModel model, int32_t load_teeth, int32_t motor_teeth, Q16_16 in_position_deg,
                           Q16_16 deadband_deg, Q16_16 supply_v) {
  ServoConfig c;
  c.encoder = {65536, motor_teeth, load_teeth};
  c.trajectory.model = model;
  c.trajectory.u_max_v = Q16_16::from_ratio(65, 10);  // 90 % of the 7.2 V supply: the rest is the loop's headroom
  c.trajectory.rate_limit_dps = Q16_16{};
  c.trajectory.tick_hz = kTickHz;
  // Closed-loop poles wn = 8 rad/s, zeta = 0.9; Ti = 1 s for what the model misses.
  c.pid = pid_for(model, 8000, 900, 1000, supply_v);
  c.soft_limit_deg = Q16_16::from_int(44);  // 1 deg inside the limit switches at 45 deg
  c.in_position_deg = in_position_deg;
  c.in_position_ticks = 100;
  c.deadband_deg = deadband_deg;
  // A joint the relay disconnects coasts on its residual rate (horizontal
  // coast time constant 2.6 s): over the 100 ms window it may have moved at
  // most 0.003 deg/s on average, i.e. 0.3 mdeg.
  c.in_position_rate_dps = Q16_16::from_ratio(3, 1000);
  c.observer_bandwidth_rad_s = 50;
  return c;
}

constexpr FirmwareConfig make_default_config() {
  FirmwareConfig c;
  c.supply_v = Q16_16::from_ratio(72, 10);
  const AxisModel horizontal{Q16_16::from_ratio(46819, 100000), Q16_16::from_ratio(20850, 10000)};
  const AxisModel vertical{Q16_16::from_ratio(129782, 100000), Q16_16::from_ratio(14748, 10000)};
  // In-position window 0.01 deg (a tenth of the 0.1 dB pointing loss of the
  // 0.3 m dish), re-engage beyond 0.03 deg; encoder steps at the load are
  // 0.0014 deg horizontal and 0.0079 deg vertical.
  c.servo[0] = servo_defaults(horizontal, 200, 50, Q16_16::from_ratio(10, 1000), Q16_16::from_ratio(30, 1000), c.supply_v);
  c.servo[1] = servo_defaults(vertical, 70, 100, Q16_16::from_ratio(10, 1000), Q16_16::from_ratio(30, 1000), c.supply_v);
  c.relay = RelaySwitch::Config{};
  c.relay.tick_hz = kTickHz;
  // Stopped: fewer than 2 counts in 100 ms (0.11 deg/s horizontal, 0.6 deg/s
  // vertical at the load). The servo has already brought the joint to rest.
  c.relay.stop_rate_counts_per_s = 20;
  c.relay.stop_window_ms = 100;
  c.commands = {44000};
  // Realign when the RSL is 0.8 dB below plan for 2 s: operators accept 1-2 dB,
  // and the filtered reading's noise (0.3 dB / sqrt(16)) is far below it.
  c.rsl.alarm_margin_cdb = 80;
  c.rsl.hysteresis_cdb = 30;
  return c;
}

}  // namespace

PidConfig servo_pid_for(const AxisModel& model, int32_t wn_mrad_s, int32_t zeta_milli, int32_t ti_ms, Q16_16 supply_v) {
  return pid_for(model, wn_mrad_s, zeta_milli, ti_ms, supply_v);
}

// Computed by the compiler: a constant in flash, not code that builds it.
constexpr FirmwareConfig kDefaultFirmwareConfig = make_default_config();

FirmwareConfig default_firmware_config() { return kDefaultFirmwareConfig; }

}  // namespace aa::fw
