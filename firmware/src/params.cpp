#include "aa/fw/params.hpp"

#include "aa/fw/fixed_point.hpp"

namespace aa::fw {

int32_t param_value(const ParamSources& from, ParamId id) {
  const bool q2 = id == ParamId::q2_kp || id == ParamId::q2_ti || id == ParamId::q2_td;
  const PidConfig& pid = q2 ? from.pid_q2 : from.pid_q1;
  switch (id) {
    case ParamId::q1_kp:
    case ParamId::q2_kp: return to_milli(pid.gain);  // V/deg (Q16.16) to mV/deg
    case ParamId::q1_ti:
    case ParamId::q2_ti: return pid.integral_time_us / 1000;
    case ParamId::q1_td:
    case ParamId::q2_td: return pid.derivative_time_us / 1000;
    case ParamId::expected_rsl: return from.rsl.expected_rsl_cdbm;
    case ParamId::alarm_margin: return from.rsl.alarm_margin_cdb;
    case ParamId::hysteresis: return from.rsl.hysteresis_cdb;
    case ParamId::hold: return sat_i32(int64_t{from.rsl.hold_ms});
  }
  return 0;  // unreachable: every id is above
}

PidConfig with_gains(PidConfig pid, const GainsCommand& gains) {
  pid.gain = Q16_16::from_ratio(gains.kp_mv_per_deg, 1000);
  pid.integral_time_us = gains.ti_ms * 1000;
  pid.derivative_time_us = gains.td_ms * 1000;
  pid.derivative_filter_time_us = pid.derivative_time_us / 20;
  return pid;
}

}  // namespace aa::fw
