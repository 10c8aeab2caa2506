#include "aa/fw/commands.hpp"

#include "aamsg_command_t.h"

namespace aa::fw {
namespace {

Q16_16 mdeg_to_deg(int32_t mdeg) { return Q16_16::from_ratio(mdeg, 1000); }

bool within(int32_t value, int32_t lo, int32_t hi) { return value >= lo && value <= hi; }

DecodedCommand reject(DecodedCommand decoded, const char* reason) {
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
    return reject(decoded, "frame is not an aamsg.command_t");
  }
  decoded.seq = message.seq;
  decoded.kind = message.kind;
  Command& c = decoded.command;
  c.seq = message.seq;
  if (!within(message.kind, 0, 9)) return reject(decoded, "unknown command kind");
  c.kind = static_cast<CommandKind>(message.kind);
  const bool needs_axis = c.kind == CommandKind::jog || c.kind == CommandKind::set_gains;
  if (needs_axis && !within(message.axis, 0, 1)) return reject(decoded, "axis must be 0 (q1) or 1 (q2)");
  c.axis = message.axis == 1 ? hal::Axis::q2 : hal::Axis::q1;
  switch (c.kind) {
    case CommandKind::stop:
      break;
    case CommandKind::go_to:
      for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
        if (!within(message.q_mdeg[i], -limits.soft_limit_mdeg, limits.soft_limit_mdeg)) {
          return reject(decoded, i == 0 ? "q1 target beyond the soft limit" : "q2 target beyond the soft limit");
        }
        c.target_deg[i] = mdeg_to_deg(message.q_mdeg[i]);
      }
      break;
    case CommandKind::jog:
      if (!within(message.delta_mdeg, -2 * limits.soft_limit_mdeg, 2 * limits.soft_limit_mdeg)) {
        return reject(decoded, "jog larger than the travel");
      }
      c.delta_deg = mdeg_to_deg(message.delta_mdeg);
      break;
    case CommandKind::set_gains:
      if (!within(message.kp_mv_per_deg, 1, limits.max_kp_mv_per_deg)) return reject(decoded, "kp out of range");
      if (!within(message.ti_ms, 0, limits.max_ti_ms)) return reject(decoded, "ti out of range");
      if (!within(message.td_ms, 0, limits.max_td_ms)) return reject(decoded, "td out of range");
      c.gains = {message.kp_mv_per_deg, message.ti_ms, message.td_ms};
      break;
    case CommandKind::set_expected_rsl:
      // Inside the ADC's range with room for the alarm margin below it.
      if (!within(message.expected_rsl_cdbm, -9000, -1100)) return reject(decoded, "expected RSL out of range");
      c.expected_rsl_cdbm = message.expected_rsl_cdbm;
      break;
    case CommandKind::set_thresholds:
      if (!within(message.alarm_margin_cdb, 1, 10000)) return reject(decoded, "alarm margin out of range");
      if (!within(message.hysteresis_cdb, 0, message.alarm_margin_cdb)) return reject(decoded, "hysteresis out of range");
      if (!within(message.hold_ms, 0, 600000)) return reject(decoded, "hold time out of range");
      c.alarm_margin_cdb = message.alarm_margin_cdb;
      c.hysteresis_cdb = message.hysteresis_cdb;
      c.hold_ms = message.hold_ms;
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
