#include "aa/fw/command_handler.hpp"

#include <cstddef>

namespace aa::fw {

const char* CommandHandler::run(const Command& c) {
  const char* refusal = fault_refusal(c);
  if (refusal != nullptr) return refusal;
  switch (c.kind) {
    case CommandKind::stop:
      p_.align.abort();
      p_.motion.stop_motion();
      return nullptr;
    case CommandKind::go_to:
      p_.align.manual();
      p_.motion.start_goto(c.target_deg);
      return nullptr;
    case CommandKind::jog: {
      const AxisServo& servo = p_.servos[hal::index(c.axis)];
      if (!jog_target_ok(servo.target_deg(), c.delta_deg, limits_)) return "jog would pass the soft limit";
      p_.align.manual();
      p_.motion.start_leg(c.axis, servo.target_deg() + c.delta_deg);
      return nullptr;
    }
    case CommandKind::start_align:
      p_.align.start_align();
      return nullptr;
    case CommandKind::clear_fault:
      return clear_fault();
    case CommandKind::abort:
      p_.align.abort();
      return nullptr;
    case CommandKind::hold:
      p_.align.hold();
      return nullptr;
    case CommandKind::set_expected_rsl:
      return p_.align.set_reference(c.expected_rsl_cdbm) == hal::Status::ok ? nullptr : "expected RSL rejected by the monitor";
    case CommandKind::set_thresholds:
      return p_.rsl.set_thresholds(c.alarm_margin_cdb, c.hysteresis_cdb, static_cast<uint32_t>(c.hold_ms)) == hal::Status::ok
                 ? nullptr
                 : "thresholds rejected by the monitor";
    case CommandKind::set_gains: {
      AxisServo& servo = p_.servos[hal::index(c.axis)];
      PidConfig pid = servo.config().pid;
      pid.gain = Q16_16::from_ratio(c.gains.kp_mv_per_deg, 1000);
      pid.integral_time_us = c.gains.ti_ms * 1000;
      pid.derivative_time_us = c.gains.td_ms * 1000;
      pid.derivative_filter_time_us = pid.derivative_time_us / 20;
      const char* unstable = servo.gains_refusal(pid);
      if (servo.set_pid(pid) == hal::Status::ok) return nullptr;
      return unstable != nullptr ? unstable : "gains rejected by the PID";
    }
  }
  return "unknown command";  // unreachable: the decoder accepts only the kinds above
}

// Why a command may not run with the faults now active (nullptr: it may).
const char* CommandHandler::fault_refusal(const Command& c) const {
  const bool moves = c.kind == CommandKind::go_to || c.kind == CommandKind::jog;
  if (c.kind == CommandKind::start_align && p_.faults.active() != 0) return "fault active: no alignment until it clears";
  if (!moves) return nullptr;
  if (p_.faults.blocks_motion()) return "motion fault active: CLEAR_FAULT (latched) or wait (transient)";
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
    const auto axis = static_cast<hal::Axis>(i);
    const int side = p_.faults.limit_side(axis);
    if (side == 0 || (c.kind == CommandKind::jog && c.axis != axis)) continue;
    const Q16_16 from = p_.servos[i].angle_deg();
    const Q16_16 to = c.kind == CommandKind::jog ? p_.servos[i].target_deg() + c.delta_deg : c.target_deg[i];
    const int direction = to > from ? 1 : to < from ? -1 : 0;
    if (direction == side) return "limit fault: only motion away from the limit";
  }
  return nullptr;
}

const char* CommandHandler::clear_fault() {
  const bool relay_was = p_.faults.is_active(FaultKind::relay);
  const char* reason = p_.faults.clear(p_.relay_contact.read_contact(), p_.clock.ticks());
  if (reason == nullptr && relay_was) p_.relay.clear_fault();
  return reason;
}

}  // namespace aa::fw
