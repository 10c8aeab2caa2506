#include "aa/fw/fault_monitor.hpp"

#include <cstdint>

#include "aa/fw/ticks.hpp"
#include "aa/hal/limit_switches.hpp"

namespace aa::fw {
namespace {

constexpr uint32_t kMaxMs = 600'000;

// Wrap-safe difference of two free-running counter readings.
constexpr int32_t count_step(int32_t now, int32_t before) {
  return static_cast<int32_t>(static_cast<uint32_t>(now) - static_cast<uint32_t>(before));
}

constexpr uint32_t magnitude(int32_t x) { return x < 0 ? 0u - static_cast<uint32_t>(x) : static_cast<uint32_t>(x); }

constexpr int8_t axis_code(std::size_t i) { return static_cast<int8_t>(i); }

constexpr bool transient(FaultKind kind) { return (fault_bit(kind) & kLatchedFaults) == 0; }

FaultDetail relay_detail(RelaySwitch::Fault fault) {
  switch (fault) {
    case RelaySwitch::Fault::contact_lost: return FaultDetail::relay_lost;
    case RelaySwitch::Fault::contact_welded: return FaultDetail::relay_welded;
    case RelaySwitch::Fault::transfer_failed: return FaultDetail::relay_transfer;
    case RelaySwitch::Fault::none: break;
  }
  return FaultDetail::none;
}

FaultDetail rsl_detail(RslStatus status) {
  switch (status) {
    case RslStatus::stale: return FaultDetail::rsl_stale;
    case RslStatus::rail_low:
    case RslStatus::rail_high: return FaultDetail::rsl_rail;
    case RslStatus::read_error: return FaultDetail::rsl_read;
    case RslStatus::ok: break;
  }
  return FaultDetail::none;
}

}  // namespace

const char* fault_name(FaultKind kind) {
  switch (kind) {
    case FaultKind::stall: return "stall";
    case FaultKind::encoder: return "encoder";
    case FaultKind::limit: return "limit";
    case FaultKind::relay: return "relay";
    case FaultKind::rsl_sensor: return "rsl_sensor";
    case FaultKind::brownout: return "brownout";
    case FaultKind::overrun: return "overrun";
    case FaultKind::watchdog: return "watchdog";
  }
  return "?";
}

FaultMonitor::AxisLimits fault_limits_for(const ServoConfig& servo, Q16_16 supply_v, uint32_t tick_hz) {
  if (tick_hz == 0) return {};  // configure() refuses the zero threshold (and the rate)
  const AxisModel& m = servo.trajectory.model;
  const Q16_16 top_dps = m.gain_dps2_per_v * supply_v / m.pole_a_per_s;  // b u / a, saturating
  // counts/tick = rate * cpr * load / (360 * motor * tick_hz); rate is Q16.16 (|raw| < 2^31,
  // cpr <= 2^24, load <= 10^4: the products stay below 2^63 when divided in between).
  const uint64_t rate_raw = magnitude(top_dps.raw());
  const uint64_t per_deg_x360 = rate_raw * static_cast<uint64_t>(servo.encoder.counts_per_motor_rev) /
                                (360u * static_cast<uint64_t>(servo.encoder.gear_motor_teeth));
  const uint64_t counts_q16 = per_deg_x360 * static_cast<uint64_t>(servo.encoder.gear_load_teeth) / tick_hz;
  const uint64_t counts = (counts_q16 + 0xFFFFu) >> 16;  // rounded up
  const uint64_t jump = 2u * counts + 2u;
  FaultMonitor::AxisLimits limits;
  limits.jump_counts_per_tick = jump > 0x7FFFFFFFu ? 0x7FFFFFFFu : static_cast<uint32_t>(jump);
  limits.soft_limit_mdeg = static_cast<int32_t>(rshift_round(int64_t{servo.soft_limit_deg.raw()} * 1000, 16));
  return limits;
}

ConfigError FaultMonitor::check_config(const Config& c, const AxisLimits (&axes)[hal::kAxisCount]) {
  const ConfigError own = ConfigCheck{}
      .range(ConfigField::tick_hz, c.tick_hz, 100, 100'000)
      .range(ConfigField::stall_drive_mv, c.stall_drive_mv, 1, INT32_MAX)
      .range(ConfigField::stall_window_ms, c.stall_window_ms, 1, 60'000)
      .range(ConfigField::direction_window_ms, c.direction_window_ms, 2, 60'000)
      .range(ConfigField::overtravel_mdeg, c.overtravel_mdeg, 0, INT32_MAX)
      .range(ConfigField::rsl_invalid_ms, c.rsl_invalid_ms, 1, 60'000)
      .range(ConfigField::rsl_stuck_ms, c.rsl_stuck_ms, 0, kMaxMs)
      .range(ConfigField::overrun_ticks, c.overrun_ticks, 1, UINT32_MAX)
      .range(ConfigField::clear_hold_ms, c.clear_hold_ms, 0, kMaxMs)
      .range(ConfigField::boot_hold_ms, c.boot_hold_ms, 0, kMaxMs)
      .error();
  if (!own.ok()) return own;
  static constexpr ConfigField kStall[] = {ConfigField::stall_min_counts_0, ConfigField::stall_min_counts_1};
  static constexpr ConfigField kDirection[] = {ConfigField::direction_min_counts_0, ConfigField::direction_min_counts_1};
  static constexpr ConfigField kJump[] = {ConfigField::axes_0_jump_counts_per_tick, ConfigField::axes_1_jump_counts_per_tick};
  static constexpr ConfigField kSoft[] = {ConfigField::axes_0_soft_limit_mdeg, ConfigField::axes_1_soft_limit_mdeg};
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
    const ConfigError axis = ConfigCheck{}
        .range(kStall[i], c.stall_min_counts[i], 1, UINT32_MAX)
        .range(kDirection[i], c.direction_min_counts[i], 2, UINT32_MAX)
        .range(kJump[i], axes[i].jump_counts_per_tick, 1, UINT32_MAX)
        .range(kSoft[i], axes[i].soft_limit_mdeg, 1, INT32_MAX)
        .error();
    if (!axis.ok()) return axis;
  }
  return {};
}

hal::Status FaultMonitor::configure(const Config& c, const AxisLimits (&axes)[hal::kAxisCount]) {
  if (configured_ || !check_config(c, axes).ok()) return hal::Status::out_of_range;
  config_ = c;
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) axes_[i] = axes[i];
  configured_ = true;
  return hal::Status::ok;
}

void FaultMonitor::boot(hal::ResetCause cause, uint32_t now_ticks) {
  // The cause is history: the fault expires boot_hold_ms from now.
  if (cause == hal::ResetCause::brownout) raise(FaultKind::brownout, -1, FaultDetail::none, now_ticks);
  if (cause == hal::ResetCause::watchdog) raise(FaultKind::watchdog, -1, FaultDetail::none, now_ticks);
}

void FaultMonitor::push(FaultKind kind, bool raised, int8_t axis, FaultDetail detail, uint32_t now_ticks) {
  // Full: the oldest is overwritten (the records keep the counts).
  const std::size_t slot = (event_head_ + event_count_) % kEventQueue;
  events_[slot] = {kind, raised, axis, detail, now_ticks, active_};
  if (event_count_ < kEventQueue) {
    ++event_count_;
  } else {
    event_head_ = (event_head_ + 1) % kEventQueue;
  }
}

void FaultMonitor::raise(FaultKind kind, int8_t axis, FaultDetail detail, uint32_t now_ticks) {
  const std::size_t k = static_cast<std::size_t>(kind);
  quiet_ticks_[k] = 0;
  if (is_active(kind)) return;  // one record per episode
  active_ |= fault_bit(kind);
  Record& r = records_[k];
  r.raised = sat_inc(r.raised);
  r.last_tick = now_ticks;
  r.axis = axis;
  r.detail = detail;
  push(kind, true, axis, detail, now_ticks);
}

bool FaultMonitor::pop_event(Event& event) {
  if (event_count_ == 0) return false;
  event = events_[event_head_];
  event_head_ = (event_head_ + 1) % kEventQueue;
  --event_count_;
  return true;
}

void FaultMonitor::check_encoder(std::size_t i, const AxisSense& a, uint32_t now_ticks) {
  AxisState& s = axis_state_[i];
  if (!a.counts_ok) {
    s.read_error_run = sat_inc(s.read_error_run);
    if (s.read_error_run > config_.encoder_read_errors) raise(FaultKind::encoder, axis_code(i), FaultDetail::encoder_read, now_ticks);
    return;
  }
  s.read_error_run = 0;
  if (s.has_counts && magnitude(count_step(a.counts, s.last_counts)) > axes_[i].jump_counts_per_tick) {
    raise(FaultKind::encoder, axis_code(i), FaultDetail::encoder_jump, now_ticks);
  }
}

void FaultMonitor::check_drive(std::size_t i, const AxisSense& a, int32_t drive_mv, uint32_t now_ticks) {
  AxisState& s = axis_state_[i];
  const int sign = drive_mv >= config_.stall_drive_mv ? 1 : drive_mv <= -config_.stall_drive_mv ? -1 : 0;
  if (sign == 0 || !a.counts_ok || !s.has_counts) {
    s.stall_ticks = 0;
    s.stall_path_counts = 0;
    s.direction_sign = 0;
    return;
  }
  // Stall: too little travel under drive, in either direction.
  s.stall_path_counts = sat_add_u32(s.stall_path_counts, magnitude(count_step(a.counts, s.last_counts)));
  if (++s.stall_ticks >= ms_to_ticks(config_.stall_window_ms, config_.tick_hz)) {
    if (s.stall_path_counts < config_.stall_min_counts[i]) raise(FaultKind::stall, axis_code(i), FaultDetail::none, now_ticks);
    s.stall_ticks = 0;
    s.stall_path_counts = 0;
  }
  // Direction: counts against the drive and speeding up.
  if (sign != s.direction_sign) {
    s.direction_sign = sign;
    s.direction_ticks = 0;
    s.direction_start = a.counts;
  }
  const uint32_t window = ms_to_ticks(config_.direction_window_ms, config_.tick_hz);
  if (++s.direction_ticks == window / 2) s.direction_half = a.counts;
  if (s.direction_ticks < window) return;
  const int32_t first = count_step(s.direction_half, s.direction_start) * sign;   // > 0: with the drive
  const int32_t second = count_step(a.counts, s.direction_half) * sign;
  const bool against = first <= 0 && second < 0;
  const bool speeding_up = magnitude(second) > magnitude(first) + 1u;  // by more than the quantization
  const bool far_enough = magnitude(first) + magnitude(second) >= config_.direction_min_counts[i];
  if (against && speeding_up && far_enough) raise(FaultKind::encoder, axis_code(i), FaultDetail::encoder_direction, now_ticks);
  s.direction_ticks = 0;
  s.direction_start = a.counts;
}

void FaultMonitor::check_limits(const MotionSense& sense, uint32_t now_ticks) {
  constexpr uint8_t kLow[hal::kAxisCount] = {hal::kLimitQ1Low, hal::kLimitQ2Low};
  constexpr uint8_t kHigh[hal::kAxisCount] = {hal::kLimitQ1High, hal::kLimitQ2High};
  bool any = false;
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
    const int32_t beyond_mdeg = sat_add(axes_[i].soft_limit_mdeg, config_.overtravel_mdeg);
    const int32_t angle = sense.axis[i].angle_mdeg;
    const bool high_switch = (sense.limits_pressed & kHigh[i]) != 0;
    const bool low_switch = (sense.limits_pressed & kLow[i]) != 0;
    const int side = high_switch || (!low_switch && angle > beyond_mdeg) ? 1
                     : low_switch || angle < -beyond_mdeg           ? -1
                                                                    : 0;
    const FaultDetail detail = high_switch || low_switch ? FaultDetail::limit_switch : FaultDetail::limit_soft;
    if (side != 0) {
      // Keep the side first seen until the fault clears: the end it came from.
      if (limit_side_[i] == 0) limit_side_[i] = side;
      raise(FaultKind::limit, axis_code(i), detail, now_ticks);
      any = true;
    }
  }
  cause_[static_cast<std::size_t>(FaultKind::limit)] = any;
}

void FaultMonitor::update(const MotionSense& sense, uint32_t now_ticks) {
  if (!configured_) return;
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
    check_encoder(i, sense.axis[i], now_ticks);
    check_drive(i, sense.axis[i], i == hal::index(sense.driven_axis) ? sense.drive_mv : 0, now_ticks);
    AxisState& s = axis_state_[i];
    if (sense.axis[i].counts_ok) {
      s.last_counts = sense.axis[i].counts;
      s.has_counts = true;
    }
  }
  check_limits(sense, now_ticks);
  if (sense.relay_fault != RelaySwitch::Fault::none) {
    raise(FaultKind::relay, -1, relay_detail(sense.relay_fault), now_ticks);
  }
  // The cause is the run, not one long tick: a preempted host stretching a
  // single tick neither raises the fault nor holds it.
  overrun_run_ = sense.last_tick_us > config_.overrun_slot_us ? sat_inc(overrun_run_) : 0u;
  const bool overrun = overrun_run_ >= config_.overrun_ticks;
  cause_[static_cast<std::size_t>(FaultKind::overrun)] = overrun;
  if (overrun) raise(FaultKind::overrun, -1, FaultDetail::none, now_ticks);
  expire_transients(now_ticks);
}

void FaultMonitor::update_rsl(const hal::RslSample& sample, hal::Status read_status, RslStatus status, bool clipped,
                              uint32_t now_ticks) {
  if (!configured_) return;
  const bool invalid = status != RslStatus::ok;
  if (invalid && !rsl_invalid_) rsl_invalid_since_ = now_ticks;
  rsl_invalid_ = invalid;
  if (invalid && now_ticks - rsl_invalid_since_ >= ms_to_ticks(config_.rsl_invalid_ms, config_.tick_hz)) {
    raise(FaultKind::rsl_sensor, -1, rsl_detail(status), now_ticks);
  }
  if (read_status == hal::Status::ok && (!rsl_have_code_ || sample.seq != rsl_last_seq_)) {
    // A reading clipped at an end of the ODU's range holds its code legitimately.
    if (!rsl_have_code_ || sample.code != rsl_last_code_ || clipped) rsl_code_since_ = now_ticks;
    rsl_have_code_ = true;
    rsl_last_code_ = sample.code;
    rsl_last_seq_ = sample.seq;
  }
  // Without a new sample a stuck verdict stands until a different code arrives.
  const bool stuck = config_.rsl_stuck_ms > 0 && rsl_have_code_ &&
                     now_ticks - rsl_code_since_ >= ms_to_ticks(config_.rsl_stuck_ms, config_.tick_hz);
  if (stuck) raise(FaultKind::rsl_sensor, -1, FaultDetail::rsl_stuck, now_ticks);
  cause_[static_cast<std::size_t>(FaultKind::rsl_sensor)] = invalid || stuck;
}

void FaultMonitor::expire_transients(uint32_t now_ticks) {
  // Only an active transient fault has anything to expire (the loop below
  // skips every other kind): none, the usual tick, costs one test.
  if ((active_ & ~kLatchedFaults) == 0) return;
  for (std::size_t k = 0; k < kFaultKinds; ++k) {
    const auto kind = static_cast<FaultKind>(k);
    if (!transient(kind) || !is_active(kind)) continue;
    quiet_ticks_[k] = cause_[k] ? 0u : sat_inc(quiet_ticks_[k]);
    const bool boot_fault = kind == FaultKind::brownout || kind == FaultKind::watchdog;
    const uint32_t hold_ms = boot_fault ? config_.boot_hold_ms : config_.clear_hold_ms;
    if (quiet_ticks_[k] < ms_to_ticks(hold_ms, config_.tick_hz)) continue;
    active_ &= ~fault_bit(kind);
    if (kind == FaultKind::limit) limit_side_[0] = limit_side_[1] = 0;
    push(kind, false, -1, FaultDetail::none, now_ticks);
  }
}

AckReason FaultMonitor::clear(hal::RelayContact contact_now, uint32_t now_ticks) {
  if ((active_ & kLatchedFaults) == 0) return AckReason::no_latched_fault;
  // The relay in fault rests its coil: the contact must read the rest contact.
  if (is_active(FaultKind::relay) && contact_now != hal::RelayContact::horizontal) {
    return AckReason::relay_still_disagrees;
  }
  for (const AxisState& s : axis_state_) {
    if (is_active(FaultKind::encoder) && s.read_error_run > 0) return AckReason::encoder_still_failing;
  }
  for (const FaultKind kind : {FaultKind::stall, FaultKind::encoder, FaultKind::relay}) {
    if (!is_active(kind)) continue;
    active_ &= ~fault_bit(kind);
    push(kind, false, -1, FaultDetail::none, now_ticks);
  }
  for (AxisState& s : axis_state_) {
    s.stall_ticks = 0;
    s.stall_path_counts = 0;
    s.direction_sign = 0;
  }
  return AckReason::none;
}

bool FaultMonitor::allows_drive(hal::Axis axis, int heading) const {
  if (blocks_motion()) return false;
  return !is_active(FaultKind::limit) || limit_side_[hal::index(axis)] != heading;
}

}  // namespace aa::fw
