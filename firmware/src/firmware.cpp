#include "aa/fw/firmware.hpp"

#include <algorithm>
#include <cstring>

#include "aa/hal/channels.hpp"
#include "aamsg_align_event_t.h"
#include "aamsg_align_status_t.h"
#include "aamsg_command_ack_t.h"
#include "aamsg_fault_event_t.h"
#include "aamsg_fault_status_t.h"
#include "aamsg_servo_status_t.h"

// The supervisor's modes are the telemetry's MODE_* numbers.
static_assert(static_cast<int>(aa::fw::AlignMode::monitor) == AAMSG_ALIGN_STATUS_T_MODE_MONITOR);
static_assert(static_cast<int>(aa::fw::AlignMode::verify) == AAMSG_ALIGN_STATUS_T_MODE_VERIFY);
static_assert(static_cast<int>(aa::fw::AlignMode::peak) == AAMSG_ALIGN_STATUS_T_MODE_PEAK);
static_assert(static_cast<int>(aa::fw::AlignMode::acquire) == AAMSG_ALIGN_STATUS_T_MODE_ACQUIRE);
static_assert(static_cast<int>(aa::fw::AlignMode::hold) == AAMSG_ALIGN_STATUS_T_MODE_HOLD);
static_assert(static_cast<int>(aa::fw::AlignMode::manual) == AAMSG_ALIGN_STATUS_T_MODE_MANUAL);
static_assert(static_cast<int>(aa::fw::AlignMode::fault) == AAMSG_ALIGN_STATUS_T_MODE_FAULT);
static_assert(static_cast<int>(aa::fw::AlignMode::parked) == AAMSG_ALIGN_STATUS_T_MODE_PARKED);
static_assert(aa::fw::kAlignModeCount == AAMSG_ALIGN_STATUS_T_MODE_PARKED + 1);

namespace aa::fw {
namespace {

// The task table: name, entry, period and offset in 1 ms ticks, budget in us.
constexpr std::array<Task<Firmware>, Firmware::kTaskCount> kFirmwareTasks = {{
    {"servo", &Firmware::servo_task, 1, 0, 200},          // 1 kHz: sensors, sequencer, servos, relay, bridge
    {"align", &Firmware::align_task, 10, 5, 300},         // 100 Hz: RSL monitor, alignment supervisor
    {"commands", &Firmware::command_task, 10, 3, 300},    // 100 Hz: decode, validate, acknowledge
    {"telemetry", &Firmware::telemetry_task, 50, 7, 400}, // 20 Hz: servo_status_t, align_status_t
}};

int32_t to_milli(Q16_16 x) { return static_cast<int32_t>(rshift_round(int64_t{x.raw()} * 1000, 16)); }

// Encodes one LCM record with its lcm-gen C encoder and sends it on channel.
template <typename Message, typename Encode>
void send_record(hal::TelemetryPort& port, hal::Channel channel, const Message& message, Encode encode) {
  std::array<uint8_t, hal::kMaxFrameBytes> buffer{};
  const int len = encode(buffer.data(), 0, static_cast<int>(buffer.size()), &message);
  if (len > 0) port.send(static_cast<uint8_t>(channel), buffer.data(), static_cast<std::size_t>(len));
}

}  // namespace

Firmware::Firmware(hal::Board& board)
    : board_(board),
      relay_(board.relay_coil, board.relay_contact, board.encoders),
      nv_position_(board.nv),
      align_(*this, rsl_, nv_position_),
      scheduler_(*this, kFirmwareTasks, board.cycles) {}

ConfigError Firmware::check_config(const FirmwareConfig& config) {
  static constexpr const char* kServo[hal::kAxisCount] = {"servo[0]", "servo[1]"};
  if (config.supply_v <= Q16_16{}) return in_part("firmware", check(true, "supply_v", "must be positive"));
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
    const ConfigError e = AxisServo::check_config(config.servo[i]);
    if (!e.ok()) return in_part(kServo[i], e);
  }
  const FaultMonitor::AxisLimits limits[hal::kAxisCount] = {
      fault_limits_for(config.servo[0], config.supply_v, config.faults.tick_hz),
      fault_limits_for(config.servo[1], config.supply_v, config.faults.tick_hz)};
  const RslMonitor::Config& rsl = config.rsl;
  const ConfigError parts[] = {
      in_part("align", AlignmentSupervisor::check_config(config.align)), in_part("rsl", RslMonitor::check_config(rsl)),
      in_part("relay", RelaySwitch::check_config(config.relay)),
      in_part("faults", FaultMonitor::check_config(config.faults, limits)),
      // The reading clips at the ends of the ODU's range: a plan at or above its top reads as the top,
      // always; an alarm threshold (expected - margin) at or below its bottom could never be crossed.
      in_part("faults", check(config.faults.rsl_range_max_cdbm <= rsl.expected_rsl_cdbm, "rsl_range_max_cdbm",
                              "is at or below the expected RSL", config.faults.rsl_range_max_cdbm, rsl.expected_rsl_cdbm)),
      in_part("faults", check(config.faults.rsl_range_min_cdbm >= rsl.expected_rsl_cdbm - rsl.alarm_margin_cdb,
                              "rsl_range_min_cdbm", "is not below the alarm threshold (the expected RSL less the alarm margin)",
                              config.faults.rsl_range_min_cdbm, rsl.expected_rsl_cdbm - rsl.alarm_margin_cdb))};
  for (const ConfigError& e : parts) {
    if (!e.ok()) return e;
  }
  return {};
}

ConfigError Firmware::init(const FirmwareConfig& config) {
  board_.motor.set_output(hal::DriveMode::coast, 0);
  board_.brake.set_released(false);
  if (configured_) return in_part("firmware", check(true, "init", "was already called"));
  const ConfigError refused = check_config(config);
  if (!refused.ok()) return refused;
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) servos_[i].configure(config.servo[i]);
  relay_.init(config.relay);
  rsl_.configure(config.rsl);
  nv_position_.set_offset(config.nv_position_offset);
  align_.configure(config.align);
  const FaultMonitor::AxisLimits limits[hal::kAxisCount] = {
      fault_limits_for(config.servo[0], config.supply_v, config.faults.tick_hz),
      fault_limits_for(config.servo[1], config.supply_v, config.faults.tick_hz)};
  faults_.configure(config.faults, limits);
  faults_.boot(board_.watchdog.reset_cause(), board_.clock.ticks());
  config_ = config;
  configured_ = true;
  return {};
}

void Firmware::tick() {
  if (configured_) scheduler_.run_tick();
}

void Firmware::servo_task() {
  watch_faults();
  run_sequencer();
  // Only the servo of the axis the relay has verified may drive; the other
  // one's motor is disconnected.
  const hal::Axis connected = relay_.selected();
  AxisServo& driven = servos_[hal::index(connected)];
  AxisServo& disconnected = servos_[hal::index(hal::other_axis(connected))];
  Q16_16 volts = driven.update(relay_.ready());
  disconnected.update(false);
  // Judged by where the servo is heading, not by the sign of the voltage: a
  // move away from a limit brakes towards it at its end.
  const Q16_16 to_go = driven.target_deg() - driven.angle_deg();
  const int heading = to_go > Q16_16{} ? 1 : to_go < Q16_16{} ? -1 : 0;
  if (volts != Q16_16{} && !faults_.allows_drive(connected, heading)) {
    halt();
    volts = Q16_16{};  // drive_for(0): the bridge brakes
  }
  drive_ = relay_.update(drive_for(volts));
  board_.motor.set_output(drive_.mode, drive_.duty_q15);
  driven.applied(volts_of(drive_));
  disconnected.applied(Q16_16{});
  board_.brake.set_released(brake_released());
  board_.watchdog.kick();
}

// Sensors into the servos and the fault monitor; a new motion fault halts at once.
void Firmware::watch_faults() {
  MotionSense sense;
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
    AxisSense& a = sense.axis[i];
    a.counts_ok = board_.encoders.read_counts(static_cast<hal::Axis>(i), a.counts) == hal::Status::ok;
    if (a.counts_ok) servos_[i].sense(a.counts);
    a.angle_mdeg = to_milli(servos_[i].encoder_angle_deg());
  }
  sense.driven_axis = relay_.selected();
  sense.drive_mv = to_milli(volts_of(drive_));
  sense.limits_pressed = board_.limits.read_pressed();
  sense.relay_fault = relay_.fault();
  sense.last_tick_us = scheduler_.last_tick_us();
  const uint32_t before = faults_.active();
  faults_.update(sense, board_.clock.ticks());
  const uint32_t stopping = kMotionFaults | fault_bit(FaultKind::limit);
  if ((faults_.active() & ~before & stopping) != 0) halt();
  FaultMonitor::Event event{};
  while (faults_.pop_event(event)) send_fault_event(event);
}

// Safe state: every servo idle, the legs dropped, a switch whose coil has not
// changed yet cancelled (the relay stays put; one in transfer finishes, with
// the bridge coasting, rather than switching back); the bridge brakes from
// this tick on.
void Firmware::halt() {
  for (AxisServo& servo : servos_) servo.halt();
  motion_ = Motion::idle;
  leg_count_ = 0;
  leg_index_ = 0;
  if (relay_.state() != RelaySwitch::State::transferring) relay_.request(relay_.selected());
}

// Released to move; engaged in a motion fault, and at a limit unless a move
// away from it was accepted.
bool Firmware::brake_released() const {
  if (faults_.blocks_motion()) return false;
  return !faults_.is_active(FaultKind::limit) || motion_ != Motion::idle;
}

Q16_16 Firmware::volts_of(DriveCommand drive) const {
  const Q16_16 volts = Q16_16::from_raw(sat_i32(int64_t{config_.supply_v.raw()} * drive.duty_q15 / hal::kDutyFullQ15));
  if (drive.mode == hal::DriveMode::forward) return volts;
  if (drive.mode == hal::DriveMode::reverse) return -volts;
  return Q16_16{};
}

DriveCommand Firmware::drive_for(Q16_16 volts) const {
  if (volts == Q16_16{}) return {hal::DriveMode::brake, 0};  // hold: shorted winding resists being turned
  const Q16_16 fraction = std::min(abs(volts) / config_.supply_v, Q16_16::from_int(1));
  const auto duty = static_cast<uint16_t>(rshift_round(int64_t{fraction.raw()} * hal::kDutyFullQ15, 16));
  return {volts > Q16_16{} ? hal::DriveMode::forward : hal::DriveMode::reverse, duty};
}

void Firmware::run_sequencer() {
  if (motion_ == Motion::idle) return;
  const Leg& leg = legs_[leg_index_];
  AxisServo& servo = servos_[hal::index(leg.axis)];
  if (motion_ == Motion::switching) {
    relay_.request(leg.axis);
    if (relay_.ready() && relay_.selected() == leg.axis) {
      // Validated when the command was accepted; a refusal here ends the motion rather than hanging it.
      motion_ = servo.move_to(leg.target_deg, leg.rate_limit_dps) == hal::Status::ok ? Motion::moving : Motion::idle;
    }
    return;
  }
  if (!servo.in_position()) return;
  ++leg_index_;
  motion_ = leg_index_ < leg_count_ ? Motion::switching : Motion::idle;
}

void Firmware::start_goto(const Q16_16 (&target_deg)[hal::kAxisCount], Q16_16 rate_limit_dps) {
  // Connected axis first: a combined move switches the relay at most once.
  leg_count_ = 0;
  leg_index_ = 0;
  for (const hal::Axis axis : {relay_.target(), hal::other_axis(relay_.target())}) {
    const AxisServo& servo = servos_[hal::index(axis)];
    const Q16_16 target = target_deg[hal::index(axis)];
    const bool already_there = servo.in_position() && servo.target_deg() == target;
    if (!already_there && abs(target - servo.angle_deg()) > servo.config().in_position_deg / Q16_16::from_int(2)) {
      legs_[leg_count_++] = {axis, target, rate_limit_dps};
    }
  }
  motion_ = leg_count_ > 0 ? Motion::switching : Motion::idle;
}

void Firmware::start_leg(hal::Axis axis, Q16_16 target_deg) {
  legs_[0] = {axis, target_deg, Q16_16{}};
  leg_count_ = 1;
  leg_index_ = 0;
  motion_ = Motion::switching;
}

void Firmware::stop_motion() {
  AxisServo& servo = servos_[hal::index(legs_[leg_index_].axis)];
  if (motion_ == Motion::moving && servo.wants_drive()) {
    servo.stop();
    leg_count_ = leg_index_ + 1;  // finish braking on this leg, drop the rest
  } else {
    motion_ = Motion::idle;
  }
}

bool Firmware::move_to(const int32_t (&target_mdeg)[2], int32_t max_rate_mdeg_s) {
  if (fault()) return false;
  Q16_16 target[hal::kAxisCount];
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
    if (target_mdeg[i] < -config_.commands.soft_limit_mdeg || target_mdeg[i] > config_.commands.soft_limit_mdeg) return false;
    target[i] = Q16_16::from_ratio(target_mdeg[i], 1000);
  }
  start_goto(target, Q16_16::from_ratio(std::max<int32_t>(max_rate_mdeg_s, 0), 1000));
  return true;
}

bool Firmware::settling() const {
  return motion_ == Motion::moving && leg_index_ + 1 == leg_count_ &&
         servos_[hal::index(legs_[leg_index_].axis)].state() == ServoState::settling;
}

int32_t Firmware::rate_to_stop_within_mdeg_s(hal::Axis axis, uint32_t time_ms) const {
  // Braking at u_max decelerates by at least b u_max (the damping only helps):
  // v = b u_max t. Q16.16 deg/s^2 x V x ms -> mdeg/s, saturated.
  const TrajectoryConfig& t = servos_[hal::index(axis)].config().trajectory;
  const int64_t decel_q16 = sat_mul_wide<16>(int64_t{t.model.gain_dps2_per_v.raw()}, t.u_max_v.raw());
  return sat_i32(rshift_round(decel_q16 * time_ms, 16));
}

int32_t Firmware::angle_mdeg(hal::Axis axis) const { return to_milli(servos_[hal::index(axis)].angle_deg()); }

void Firmware::align_task() {
  hal::RslSample sample{};
  const hal::Status status = board_.rsl.read(sample);
  rsl_.update(sample, status);
  faults_.update_rsl(sample, status, rsl_.status(), rsl_.latest_cdbm(), board_.clock.ticks());
  AlignmentSupervisor::Event event{};
  if (!align_.update(event)) return;
  send_event(event);
  // The supervisor leaves a fault for monitor. An operator's HOLD or manual
  // mode from before it stands: a transient fault clears by itself and must
  // not start an alignment the operator had stopped.
  if (event.to == AlignMode::fault && event.from != AlignMode::fault) mode_before_fault_ = event.from;
  if (event.from != AlignMode::fault || event.to != AlignMode::monitor) return;
  if (mode_before_fault_ == AlignMode::manual) align_.manual();
  if (mode_before_fault_ == AlignMode::hold) align_.hold();
}

void Firmware::send_event(const AlignmentSupervisor::Event& event) {
  char reason_text[96] = {};
  std::strncpy(reason_text, event.reason, sizeof reason_text - 1);
  aamsg_align_event_t e{};
  e.utime = int64_t{board_.clock.ticks()} * 1000;
  e.from_mode = static_cast<int8_t>(event.from);
  e.to_mode = static_cast<int8_t>(event.to);
  e.rsl_cdbm = rsl_.filtered_cdbm();
  e.q_mdeg[0] = angle_mdeg(hal::Axis::q1);
  e.q_mdeg[1] = angle_mdeg(hal::Axis::q2);
  e.reason = reason_text;
  send_record(board_.telemetry, hal::Channel::align_event, e, aamsg_align_event_t_encode);
}

void Firmware::command_task() {
  std::array<uint8_t, hal::kMaxFrameBytes> frame{};
  std::size_t len = 0;
  std::size_t run = 0;
  const auto ack_fits = [this] { return board_.telemetry.room_frames() > kTelemetryReserveFrames; };
  for (std::size_t taken = 0; taken < kFramesPerRun && ack_fits(); ++taken) {
    const hal::Status status = board_.commands.receive(frame.data(), frame.size(), len);
    if (status == hal::Status::no_data) return;
    if (status != hal::Status::ok) {
      ++commands_rejected_;
      send_ack(-1, -1, AAMSG_COMMAND_ACK_T_RESULT_REJECTED, "frame too long for the command port");
      continue;
    }
    const DecodedCommand decoded = decode_command(frame.data(), len, config_.commands);
    // A refusal costs nothing to run; a valid command beyond this cycle's queue is not run.
    if (decoded.accepted && run == kCommandsPerRun) {
      commands_busy_ = sat_inc(commands_busy_);
      send_ack(decoded.seq, decoded.kind, AAMSG_COMMAND_ACK_T_RESULT_BUSY, "busy: command queue full, send it again");
      continue;
    }
    if (decoded.accepted) ++run;
    handle(decoded);
  }
}

void Firmware::handle(const DecodedCommand& decoded) {
  const Command& c = decoded.command;
  const char* reason = decoded.reason;
  bool accepted = decoded.accepted;
  if (accepted) {
    const char* refusal = fault_refusal(c);
    if (refusal != nullptr) {
      accepted = false;
      reason = refusal;
    }
  }
  if (accepted && c.kind == CommandKind::jog) {
    const AxisServo& servo = servos_[hal::index(c.axis)];
    accepted = jog_target_ok(servo.target_deg(), c.delta_deg, config_.commands);
    reason = accepted ? "" : "jog would pass the soft limit";
  }
  if (accepted) {
    switch (c.kind) {
      case CommandKind::stop: align_.abort(); stop_motion(); break;
      case CommandKind::go_to: align_.manual(); start_goto(c.target_deg); break;
      case CommandKind::jog: {
        align_.manual();
        const AxisServo& servo = servos_[hal::index(c.axis)];
        start_leg(c.axis, servo.target_deg() + c.delta_deg);
        break;
      }
      case CommandKind::start_align: align_.start_align(); break;
      case CommandKind::clear_fault:
        clear_fault(reason);
        accepted = reason == nullptr;
        break;
      case CommandKind::abort: align_.abort(); break;
      case CommandKind::hold: align_.hold(); break;
      case CommandKind::set_expected_rsl:
        accepted = align_.set_reference(c.expected_rsl_cdbm) == hal::Status::ok;
        if (!accepted) reason = "expected RSL rejected by the monitor";
        break;
      case CommandKind::set_thresholds:
        accepted = rsl_.set_thresholds(c.alarm_margin_cdb, c.hysteresis_cdb, static_cast<uint32_t>(c.hold_ms)) == hal::Status::ok;
        if (!accepted) reason = "thresholds rejected by the monitor";
        break;
      case CommandKind::set_gains: {
        PidConfig pid = servos_[hal::index(c.axis)].config().pid;
        pid.gain = Q16_16::from_ratio(c.gains.kp_mv_per_deg, 1000);
        pid.integral_time_us = c.gains.ti_ms * 1000;
        pid.derivative_time_us = c.gains.td_ms * 1000;
        pid.derivative_filter_time_us = pid.derivative_time_us / 20;
        const char* unstable = servos_[hal::index(c.axis)].gains_refusal(pid);
        accepted = servos_[hal::index(c.axis)].set_pid(pid) == hal::Status::ok;
        if (!accepted) reason = unstable != nullptr ? unstable : "gains rejected by the PID";
        break;
      }
    }
  }
  if (!accepted) ++commands_rejected_;
  send_ack(decoded.seq, decoded.kind, accepted ? AAMSG_COMMAND_ACK_T_RESULT_ACCEPTED : AAMSG_COMMAND_ACK_T_RESULT_REJECTED,
           accepted ? "" : reason);
}

// Why a command may not run with the faults now active (nullptr: it may).
const char* Firmware::fault_refusal(const Command& c) const {
  const bool moves = c.kind == CommandKind::go_to || c.kind == CommandKind::jog;
  if (c.kind == CommandKind::start_align && faults_.active() != 0) return "fault active: no alignment until it clears";
  if (!moves) return nullptr;
  if (faults_.blocks_motion()) return "motion fault active: CLEAR_FAULT (latched) or wait (transient)";
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
    const auto axis = static_cast<hal::Axis>(i);
    const int side = faults_.limit_side(axis);
    if (side == 0 || (c.kind == CommandKind::jog && c.axis != axis)) continue;
    const Q16_16 from = servos_[i].angle_deg();
    const Q16_16 to = c.kind == CommandKind::jog ? servos_[i].target_deg() + c.delta_deg : c.target_deg[i];
    const int direction = to > from ? 1 : to < from ? -1 : 0;
    if (direction == side) return "limit fault: only motion away from the limit";
  }
  return nullptr;
}

void Firmware::clear_fault(const char*& reason) {
  const bool relay_was = faults_.is_active(FaultKind::relay);
  reason = faults_.clear(board_.relay_contact.read_contact(), board_.clock.ticks());
  if (reason == nullptr && relay_was) relay_.clear_fault();
  FaultMonitor::Event event{};
  while (faults_.pop_event(event)) send_fault_event(event);
}

void Firmware::send_fault_event(const FaultMonitor::Event& event) {
  char reason_text[64] = {};
  std::strncpy(reason_text, fault_name(event.kind), sizeof reason_text - 1);
  aamsg_fault_event_t e{};
  e.utime = int64_t{event.tick} * 1000;
  e.kind = static_cast<int8_t>(event.kind);
  e.raised = event.raised ? 1 : 0;
  e.axis = event.axis;
  e.detail = static_cast<int8_t>(event.detail);
  e.active_mask = static_cast<int32_t>(event.active_mask);
  e.reason = reason_text;
  send_record(board_.telemetry, hal::Channel::fault_event, e, aamsg_fault_event_t_encode);
}

void Firmware::send_fault_status() {
  aamsg_fault_status_t f{};
  static_assert(sizeof f.raised / sizeof f.raised[0] == kFaultKinds, "fault_status_t has one slot per FaultKind");
  f.utime = int64_t{board_.clock.ticks()} * 1000;
  f.active_mask = static_cast<int32_t>(faults_.active());
  f.latched_mask = static_cast<int32_t>(faults_.active() & kLatchedFaults);
  f.brake_released = brake_released() ? 1 : 0;
  for (std::size_t k = 0; k < kFaultKinds; ++k) {
    const FaultMonitor::Record& r = faults_.record(static_cast<FaultKind>(k));
    f.raised[k] = static_cast<int32_t>(std::min<uint32_t>(r.raised, 0x7FFFFFFF));
    f.last_raised_ms[k] = r.raised == 0 ? -1 : static_cast<int32_t>(r.last_tick & 0x7FFFFFFF);
    f.axis[k] = r.axis;
    f.detail[k] = static_cast<int8_t>(r.detail);
  }
  send_record(board_.telemetry, hal::Channel::fault_status, f, aamsg_fault_status_t_encode);
}

void Firmware::send_ack(int32_t seq, int8_t kind, int8_t result, const char* reason) {
  char reason_text[96] = {};
  std::strncpy(reason_text, reason, sizeof reason_text - 1);
  aamsg_command_ack_t ack{};
  ack.utime = int64_t{board_.clock.ticks()} * 1000;
  ack.seq = seq;
  ack.kind = kind;
  ack.result = result;
  ack.reason = reason_text;
  send_record(board_.telemetry, hal::Channel::command_ack, ack, aamsg_command_ack_t_encode);
}

void Firmware::telemetry_task() {
  aamsg_servo_status_t s{};
  s.utime = int64_t{board_.clock.ticks()} * 1000;
  s.motion = static_cast<int8_t>(motion_);
  s.relay_state = static_cast<int8_t>(relay_.state());
  s.relay_axis = static_cast<int8_t>(relay_.selected());
  s.relay_fault = static_cast<int8_t>(relay_.fault());
  s.relay_switches = static_cast<int32_t>(relay_.switches());
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
    const AxisServo& servo = servos_[i];
    const ServoTerms& t = servo.terms();
    s.servo_state[i] = static_cast<int8_t>(servo.state());
    s.target_mdeg[i] = to_milli(servo.target_deg());
    s.reference_mdeg[i] = to_milli(t.reference_deg);
    s.position_mdeg[i] = to_milli(servo.angle_deg());
    s.error_mdeg[i] = to_milli(t.error_deg);
    s.rate_mdps[i] = to_milli(servo.rate_dps());
    s.feed_forward_mv[i] = to_milli(t.feed_forward_v);
    s.p_mv[i] = to_milli(t.p_v);
    s.i_mv[i] = to_milli(t.i_v);
    s.output_mv[i] = to_milli(t.output_v);
  }
  s.drive_mv = to_milli(volts_of(drive_));
  s.tick_work_max_us = static_cast<int32_t>(scheduler_.max_tick_us());
  s.commands_rejected = static_cast<int32_t>(std::min<uint32_t>(commands_rejected_, 0x7FFFFFFF));
  s.commands_busy = static_cast<int32_t>(std::min<uint32_t>(commands_busy_, 0x7FFFFFFF));
  s.commands_lost = static_cast<int32_t>(std::min<uint32_t>(board_.commands.lost_frames(), 0x7FFFFFFF));
  send_record(board_.telemetry, hal::Channel::servo_status, s, aamsg_servo_status_t_encode);
  const AlignmentSupervisor::Status a = align_.status();
  aamsg_align_status_t m{};
  m.utime = s.utime;
  m.mode = static_cast<int8_t>(a.mode);
  m.alarm = rsl_.alarm() ? 1 : 0;
  m.fade = a.fade ? 1 : 0;
  m.beyond_mount = a.beyond_mount ? 1 : 0;
  m.reference_measured = a.reference_measured ? 1 : 0;
  m.noise_cdb = align_.noise_cdb();
  m.rsl_cdbm = rsl_.filtered_cdbm();
  m.rsl_expected_cdbm = rsl_.config().expected_rsl_cdbm;
  m.alarm_margin_cdb = rsl_.config().alarm_margin_cdb;
  m.best_rsl_cdbm = a.best_cdbm;
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
    m.best_q_mdeg[i] = a.best_q_mdeg[i];
    m.last_good_q_mdeg[i] = a.last_good_q_mdeg[i];
  }
  m.alignments = static_cast<int32_t>(a.alignments);
  m.search_legs = static_cast<int32_t>(a.search_legs);
  send_record(board_.telemetry, hal::Channel::align_status, m, aamsg_align_status_t_encode);
  send_fault_status();
}

}  // namespace aa::fw
