#include "aa/fw/command_handler.hpp"

#include <cstddef>
#include <initializer_list>

namespace aa::fw {
namespace {

constexpr uint32_t bits(std::initializer_list<ParamId> ids) {
  uint32_t mask = 0;
  for (const ParamId id : ids) mask |= param_bit(id);
  return mask;
}

// The groups set as one (by apply_group's index).
constexpr uint32_t kGroups[] = {bits({ParamId::q1_kp, ParamId::q1_ti, ParamId::q1_td}),
                                bits({ParamId::q2_kp, ParamId::q2_ti, ParamId::q2_td}),
                                bits({ParamId::expected_rsl}),
                                bits({ParamId::alarm_margin, ParamId::hysteresis, ParamId::hold})};

}  // namespace

AckReason CommandHandler::run(const Command& c) {
  AckReason refusal = fault_refusal(c);
  if (refusal != AckReason::none) return refusal;
  switch (c.kind) {
    case CommandKind::stop:
      p_.align.abort();
      p_.motion.stop_motion();
      return AckReason::none;
    case CommandKind::go_to:
      p_.align.manual();
      p_.motion.start_goto(c.target_deg);
      return AckReason::none;
    case CommandKind::jog: {
      const AxisServo& servo = p_.servos[hal::index(c.axis)];
      if (!jog_target_ok(servo.target_deg(), c.delta_deg, limits_)) return AckReason::jog_past_soft_limit;
      p_.align.manual();
      p_.motion.start_leg(c.axis, servo.target_deg() + c.delta_deg);
      return AckReason::none;
    }
    case CommandKind::start_align:
      p_.align.start_align();
      return AckReason::none;
    case CommandKind::commission:
      return p_.align.commission(c.bearing_mdeg, c.radius_mdeg);
    case CommandKind::clear_fault:
      return clear_fault();
    case CommandKind::abort:
      p_.align.abort();
      return AckReason::none;
    case CommandKind::hold:
      p_.align.hold();
      return AckReason::none;
    case CommandKind::get_param:
      return AckReason::none;
    case CommandKind::set_expected_rsl:
    case CommandKind::set_thresholds:
    case CommandKind::set_gains:
    case CommandKind::set_param: {
      int32_t v[kParamCount];
      values_in_force(v);
      uint32_t changed = 0;
      const auto put = [&](ParamId id, int32_t value) {
        v[index(id)] = value;
        changed |= param_bit(id);
      };
      if (c.kind == CommandKind::set_expected_rsl) put(ParamId::expected_rsl, c.expected_rsl_cdbm);
      if (c.kind == CommandKind::set_thresholds) {
        put(ParamId::alarm_margin, c.alarm_margin_cdb);
        put(ParamId::hysteresis, c.hysteresis_cdb);
        put(ParamId::hold, c.hold_ms);
      }
      if (c.kind == CommandKind::set_gains) {
        const ParamId(&gains)[3] = kGainParams[hal::index(c.axis)];
        put(gains[0], c.gains.kp_mv_per_deg);
        put(gains[1], c.gains.ti_ms);
        put(gains[2], c.gains.td_ms);
      }
      if (c.kind == CommandKind::set_param) put(static_cast<ParamId>(c.param_id), c.param_value);
      return set_params(v, changed);
    }
  }
  return AckReason::unknown_command;  // unreachable: the decoder accepts only the kinds above
}

// Why a command may not run with the faults now active (AckReason::none: it may).
AckReason CommandHandler::fault_refusal(const Command& c) const {
  const bool moves = c.kind == CommandKind::go_to || c.kind == CommandKind::jog;
  const bool aligns = c.kind == CommandKind::start_align || c.kind == CommandKind::commission;
  if (aligns && p_.faults.active() != 0) return AckReason::fault_blocks_alignment;
  if (!moves) return AckReason::none;
  if (p_.faults.blocks_motion()) return AckReason::motion_fault_active;
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
    const auto axis = static_cast<hal::Axis>(i);
    const int side = p_.faults.limit_side(axis);
    if (side == 0 || (c.kind == CommandKind::jog && c.axis != axis)) continue;
    const Q16_16 from = p_.servos[i].angle_deg();
    const Q16_16 to = c.kind == CommandKind::jog ? p_.servos[i].target_deg() + c.delta_deg : c.target_deg[i];
    const int direction = to > from ? 1 : to < from ? -1 : 0;
    if (direction == side) return AckReason::limit_fault;
  }
  return AckReason::none;
}

AckReason CommandHandler::clear_fault() {
  const bool relay_was = p_.faults.is_active(FaultKind::relay);
  AckReason reason = p_.faults.clear(p_.relay_contact.read_contact(), p_.clock.ticks());
  if (reason == AckReason::none && relay_was) p_.relay.clear_fault();
  return reason;
}

int32_t CommandHandler::param_value(ParamId id) const {
  return aa::fw::param_value({p_.servos[0].config().pid, p_.servos[1].config().pid, p_.rsl.config()}, id);
}

void CommandHandler::values_in_force(int32_t (&values)[kParamCount]) const {
  for (std::size_t i = 0; i < kParamCount; ++i) values[i] = param_value(static_cast<ParamId>(i));
}

// Puts the values of one group (kGroups) in force; why not (AckReason::none: they are).
AckReason CommandHandler::apply_group(std::size_t group, const int32_t (&v)[kParamCount]) {
  const auto at = [&v](ParamId id) { return v[index(id)]; };
  if (group < hal::kAxisCount) {
    AxisServo& servo = p_.servos[group];
    const ParamId(&gains)[3] = kGainParams[group];
    const PidConfig pid = with_gains(servo.config().pid, {at(gains[0]), at(gains[1]), at(gains[2])});
    AckReason unstable = servo.gains_refusal(pid);
    if (servo.set_pid(pid) == hal::Status::ok) return AckReason::none;
    return unstable != AckReason::none ? unstable : AckReason::gains_rejected;
  }
  if (group == hal::kAxisCount) {
    return p_.align.set_reference(at(ParamId::expected_rsl)) == hal::Status::ok ? AckReason::none : AckReason::expected_rsl_rejected;
  }
  return p_.rsl.set_thresholds(at(ParamId::alarm_margin), at(ParamId::hysteresis),
                               static_cast<uint32_t>(at(ParamId::hold))) == hal::Status::ok
             ? AckReason::none
             : AckReason::thresholds_rejected;
}

// An operator's set (the changed values are range-checked; the rest are
// those in force): in force, then stored. Only one group changes per command.
AckReason CommandHandler::set_params(const int32_t (&v)[kParamCount], uint32_t changed) {
  for (std::size_t g = 0; g < sizeof kGroups / sizeof kGroups[0]; ++g) {
    if ((changed & kGroups[g]) == 0) continue;
    AckReason refusal = apply_group(g, v);
    if (refusal != AckReason::none) return refusal;
  }
  for (std::size_t i = 0; i < kParamCount; ++i) {
    if ((changed & (uint32_t{1} << i)) != 0) stored_.value[i] = v[i];
  }
  stored_.set |= changed;
  store_state_ = p_.store.save(stored_) == hal::Status::ok ? ParamStoreState::loaded : ParamStoreState::write_failed;
  return AckReason::none;
}

void CommandHandler::restore() {
  StoredParams loaded{};
  store_state_ = p_.store.load(loaded);
  stored_ = StoredParams{};
  if (store_state_ != ParamStoreState::loaded) return;
  int32_t v[kParamCount];
  values_in_force(v);
  for (std::size_t i = 0; i < kParamCount; ++i) {
    if ((loaded.set & (uint32_t{1} << i)) != 0) v[i] = loaded.value[i];
  }
  for (std::size_t g = 0; g < sizeof kGroups / sizeof kGroups[0]; ++g) {
    const uint32_t group = loaded.set & kGroups[g];
    if (group == 0) continue;
    bool in_range = true;
    for (std::size_t i = 0; i < kParamCount; ++i) {
      if ((group & (uint32_t{1} << i)) != 0) in_range = in_range && param_range_refusal(static_cast<ParamId>(i), v[i]) == AckReason::none;
    }
    if (!in_range || apply_group(g, v) != AckReason::none) {
      store_state_ = ParamStoreState::refused;
      continue;
    }
    stored_.set |= group;
  }
  for (std::size_t i = 0; i < kParamCount; ++i) {
    if ((stored_.set & (uint32_t{1} << i)) != 0) stored_.value[i] = v[i];
  }
}

}  // namespace aa::fw
