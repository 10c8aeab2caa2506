#include "aa/fw/commands.hpp"

#include "aa/fw/params.hpp"
#include "aamsg_command_t.h"

namespace aa::fw {
namespace {

Q16_16 mdeg_to_deg(int32_t mdeg) { return Q16_16::from_ratio(mdeg, 1000); }

bool within(int32_t value, int32_t lo, int32_t hi) { return value >= lo && value <= hi; }

bool in_range(ParamId id, int32_t value) { return param_range_refusal(id, value) == AckReason::none; }

DecodedCommand reject(DecodedCommand decoded, AckReason reason) {
  decoded.accepted = false;
  decoded.reason = reason;
  return decoded;
}

}  // namespace

DecodedCommand decode_command(const uint8_t* frame, std::size_t len, const CommandLimits& limits) {
  DecodedCommand decoded;
  aamsg_command_t message{};
  // command_t is fixed-size: decoding allocates nothing. It checks the type
  // fingerprint and the length.
  if (len > 0x7FFFFFFF || aamsg_command_t_decode(frame, 0, static_cast<int>(len), &message) < 0) {
    return reject(decoded, AckReason::not_a_command);
  }
  decoded.seq = message.seq;
  decoded.kind = message.kind;
  Command& c = decoded.command;
  c.seq = message.seq;
  if (!within(message.kind, 0, 12)) return reject(decoded, AckReason::unknown_kind);
  c.kind = static_cast<CommandKind>(message.kind);
  const bool needs_axis = c.kind == CommandKind::jog || c.kind == CommandKind::set_gains;
  if (needs_axis && !within(message.axis, 0, 1)) return reject(decoded, AckReason::bad_axis);
  c.axis = message.axis == 1 ? hal::Axis::q2 : hal::Axis::q1;
  switch (c.kind) {
    case CommandKind::stop:
      break;
    case CommandKind::go_to:
      for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
        if (!within(message.q_mdeg[i], -limits.soft_limit_mdeg, limits.soft_limit_mdeg)) {
          return reject(decoded, i == 0 ? AckReason::q1_target_beyond : AckReason::q2_target_beyond);
        }
        c.target_deg[i] = mdeg_to_deg(message.q_mdeg[i]);
      }
      break;
    case CommandKind::jog:
      if (!within(message.delta_mdeg, -2 * limits.soft_limit_mdeg, 2 * limits.soft_limit_mdeg)) {
        return reject(decoded, AckReason::jog_larger_than_travel);
      }
      c.delta_deg = mdeg_to_deg(message.delta_mdeg);
      break;
    case CommandKind::set_gains: {
      const ParamId(&gains)[3] = kGainParams[hal::index(c.axis)];
      if (!in_range(gains[0], message.kp_mv_per_deg)) return reject(decoded, AckReason::kp_out_of_range);
      if (!in_range(gains[1], message.ti_ms)) return reject(decoded, AckReason::ti_out_of_range);
      if (!in_range(gains[2], message.td_ms)) return reject(decoded, AckReason::td_out_of_range);
      c.gains = {message.kp_mv_per_deg, message.ti_ms, message.td_ms};
      break;
    }
    case CommandKind::set_expected_rsl:
      // The levels the firmware converts; the monitor checks it against the ADC's range.
      if (!in_range(ParamId::expected_rsl, message.expected_rsl_cdbm)) return reject(decoded, AckReason::expected_rsl_out_of_range);
      c.expected_rsl_cdbm = message.expected_rsl_cdbm;
      break;
    case CommandKind::set_thresholds:
      if (!in_range(ParamId::alarm_margin, message.alarm_margin_cdb)) return reject(decoded, AckReason::alarm_margin_out_of_range);
      if (!in_range(ParamId::hysteresis, message.hysteresis_cdb) || message.hysteresis_cdb > message.alarm_margin_cdb) {
        return reject(decoded, AckReason::hysteresis_out_of_range);
      }
      if (!in_range(ParamId::hold, message.hold_ms)) return reject(decoded, AckReason::hold_out_of_range);
      c.alarm_margin_cdb = message.alarm_margin_cdb;
      c.hysteresis_cdb = message.hysteresis_cdb;
      c.hold_ms = message.hold_ms;
      break;
    case CommandKind::get_param:
    case CommandKind::set_param: {
      if (!within(message.param_id, 0, static_cast<int32_t>(kParamCount) - 1)) return reject(decoded, AckReason::unknown_param);
      c.param_id = message.param_id;
      const AckReason out_of_range = param_range_refusal(static_cast<ParamId>(c.param_id), message.param_value);
      if (c.kind == CommandKind::set_param && out_of_range != AckReason::none) return reject(decoded, out_of_range);
      c.param_value = message.param_value;
      break;
    }
    case CommandKind::commission:
      // The radius against the configured one, and the mode, are the supervisor's to judge.
      for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
        if (!within(message.q_mdeg[i], -limits.soft_limit_mdeg, limits.soft_limit_mdeg)) {
          return reject(decoded, i == 0 ? AckReason::q1_bearing_beyond : AckReason::q2_bearing_beyond);
        }
        c.bearing_mdeg[i] = message.q_mdeg[i];
      }
      if (message.radius_mdeg <= 0) return reject(decoded, AckReason::radius_not_positive);
      c.radius_mdeg = message.radius_mdeg;
      break;
    case CommandKind::start_align:
    case CommandKind::abort:
    case CommandKind::hold:
    case CommandKind::clear_fault:
      break;
  }
  decoded.accepted = true;
  return decoded;
}

bool jog_target_ok(Q16_16 current_deg, Q16_16 delta_deg, const CommandLimits& limits) {
  // |target| <= limit, compared exactly: target_raw / 2^16 deg against limit_mdeg / 1000 deg.
  const int64_t target_raw = int64_t{current_deg.raw()} + delta_deg.raw();  // |.| < 2^32
  const int64_t magnitude_raw = target_raw < 0 ? -target_raw : target_raw;
  return magnitude_raw * 1000 <= int64_t{limits.soft_limit_mdeg} * 65536;
}

}  // namespace aa::fw
