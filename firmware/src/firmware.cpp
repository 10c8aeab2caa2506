#include "aa/fw/firmware.hpp"

#include <algorithm>

#include "aamsg_command_ack_t.h"

namespace aa::fw {
namespace {

// The task table: name, entry, period and offset in 1 ms ticks, budget in us.
constexpr std::array<Task<Firmware>, Firmware::kTaskCount> kFirmwareTasks = {{
    {"servo", &Firmware::servo_task, 1, 0, 200},          // 1 kHz: sensors, sequencer, servos, relay, bridge
    {"align", &Firmware::align_task, 10, 5, 300}, // 100 Hz: RSL monitor, alignment supervisor
    {"commands", &Firmware::command_task, 10, 3, 300},    // 100 Hz: decode, validate, acknowledge
    {"telemetry", &Firmware::telemetry_task, 50, 7, 400}, // 20 Hz: servo_status_t, align_status_t
}};

// Every parameter of the table within its range, the error naming its key
// (part.field).
ConfigError check_params(const FirmwareConfig& config) {
  const ParamSources values{config.servo[0].pid, config.servo[1].pid, config.rsl};
  for (std::size_t i = 0; i < kParamCount; ++i) {
    const ParamInfo& p = kParams[i];
    const ConfigError e = check_range(p.field, param_value(values, static_cast<ParamId>(i)), p.min, p.max);
    if (!e.ok()) return in_part(p.part, e);
  }
  return {};
}

// The parameter store apart from the last good position, and inside the storage.
ConfigError check_nv(const FirmwareConfig& config, std::size_t nv_bytes) {
  const uint64_t params_end = uint64_t{config.nv_params_offset} + 2 * ParamStore::kSlotBytes;
  const uint64_t position_end = uint64_t{config.nv_position_offset} + 2 * NvPosition::kSlotBytes;
  const bool overlap = config.nv_params_offset < position_end && config.nv_position_offset < params_end;
  const auto saturated = [](uint64_t x) { return static_cast<uint32_t>(x > UINT32_MAX ? UINT32_MAX : x); };
  return ConfigCheck{}
      .refuse_if(overlap, ConfigField::nv_params_offset, ConfigWhy::overlaps_position_slots, config.nv_params_offset,
                 saturated(position_end))
      .refuse_if(params_end > nv_bytes, ConfigField::nv_params_offset, ConfigWhy::store_beyond_nv, saturated(params_end),
                 saturated(nv_bytes))
      .error();
}

}  // namespace

Firmware::Firmware(hal::Board& board)
    : board_(board),
      relay_(board.relay_coil, board.relay_contact, board.encoders),
      nv_position_(board.nv),
      param_store_(board.nv),
      sequencer_(servos_, relay_, faults_),
      align_(sequencer_, rsl_, nv_position_),
      commands_({align_, sequencer_, servos_, rsl_, faults_, relay_, board.relay_contact, board.clock, param_store_}),
      telemetry_(board.telemetry, board.clock),
      scheduler_(*this, kFirmwareTasks, board.cycles) {}

ConfigError Firmware::check_config(const FirmwareConfig& config) {
  static constexpr ConfigPart kServo[hal::kAxisCount] = {ConfigPart::servo0, ConfigPart::servo1};
  if (config.supply_v <= Q16_16{}) return in_part(ConfigPart::firmware, check(true, ConfigField::supply_v, ConfigWhy::must_be_positive));
  const ConfigError params = check_params(config);
  if (!params.ok()) return params;
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
    const ConfigError e = AxisServo::check_config(config.servo[i]);
    if (!e.ok()) return in_part(kServo[i], e);
  }
  const FaultMonitor::AxisLimits limits[hal::kAxisCount] = {
      fault_limits_for(config.servo[0], config.supply_v, config.faults.tick_hz),
      fault_limits_for(config.servo[1], config.supply_v, config.faults.tick_hz)};
  const ConfigError align = AlignmentSupervisor::check_config(config.align);
  if (!align.ok()) return in_part(ConfigPart::align, align);
  const ConfigError rsl = RslMonitor::check_config(config.rsl);
  if (!rsl.ok()) return in_part(ConfigPart::rsl, rsl);
  const ConfigError relay = RelaySwitch::check_config(config.relay);
  if (!relay.ok()) return in_part(ConfigPart::relay, relay);
  const ConfigError faults = FaultMonitor::check_config(config.faults, limits);
  if (!faults.ok()) return in_part(ConfigPart::faults, faults);
  return {};
}

ConfigError Firmware::init(const FirmwareConfig& config) {
  board_.motor.set_output(hal::DriveMode::coast, 0);
  board_.brake.set_released(false);
  if (configured_) return in_part(ConfigPart::firmware, check(true, ConfigField::init, ConfigWhy::already_called));
  const ConfigError refused = check_config(config);
  if (!refused.ok()) return refused;
  const ConfigError nv = in_part(ConfigPart::firmware, check_nv(config, board_.nv.size_bytes()));
  if (!nv.ok()) return nv;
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
  sequencer_.configure(config.commands.soft_limit_mdeg);
  commands_.configure(config.commands);
  param_store_.set_offset(config.nv_params_offset);
  commands_.restore();
  supply_v_ = config.supply_v;
  command_limits_ = config.commands;
  configured_ = true;
  return {};
}

void Firmware::tick() {
  if (configured_) scheduler_.run_tick();
}

void Firmware::servo_task() {
  watch_faults();
  sequencer_.run();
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
    sequencer_.halt();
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
  if ((faults_.active() & ~before & stopping) != 0) sequencer_.halt();
  send_fault_events();
}

void Firmware::send_fault_events() {
  FaultMonitor::Event event{};
  while (faults_.pop_event(event)) telemetry_.fault_event(event);
}

// Released to move; engaged in a motion fault, and at a limit unless a move
// away from it was accepted.
bool Firmware::brake_released() const {
  if (faults_.blocks_motion()) return false;
  return !faults_.is_active(FaultKind::limit) || sequencer_.motion() != Motion::idle;
}

Q16_16 Firmware::volts_of(DriveCommand drive) const {
  const Q16_16 volts = Q16_16::from_raw(sat_i32(int64_t{supply_v_.raw()} * drive.duty_q15 / hal::kDutyFullQ15));
  if (drive.mode == hal::DriveMode::forward) return volts;
  if (drive.mode == hal::DriveMode::reverse) return -volts;
  return Q16_16{};
}

DriveCommand Firmware::drive_for(Q16_16 volts) const {
  if (volts == Q16_16{}) return {hal::DriveMode::brake, 0};  // hold: shorted winding resists being turned
  const Q16_16 fraction = std::min(abs(volts) / supply_v_, Q16_16::from_int(1));
  const auto duty = static_cast<uint16_t>(rshift_round(int64_t{fraction.raw()} * hal::kDutyFullQ15, 16));
  return {volts > Q16_16{} ? hal::DriveMode::forward : hal::DriveMode::reverse, duty};
}

void Firmware::align_task() {
  hal::RslSample sample{};
  const hal::Status status = board_.rsl.read(sample);
  rsl_.update(sample, status);
  faults_.update_rsl(sample, status, rsl_.status(), rsl_.clipped(), board_.clock.ticks());
  AlignmentSupervisor::Event event{};
  if (!align_.update(event)) return;
  const int32_t q_mdeg[hal::kAxisCount] = {sequencer_.angle_mdeg(hal::Axis::q1), sequencer_.angle_mdeg(hal::Axis::q2)};
  telemetry_.align_event(event, rsl_.filtered_cdbm(), q_mdeg);
  // The supervisor leaves a fault for monitor. An operator's HOLD or manual
  // mode from before it stands: a transient fault clears by itself and must
  // not start an alignment the operator had stopped.
  if (event.to == AlignMode::fault && event.from != AlignMode::fault) mode_before_fault_ = event.from;
  if (event.from != AlignMode::fault || event.to != AlignMode::monitor) return;
  if (mode_before_fault_ == AlignMode::manual) align_.manual();
  if (mode_before_fault_ == AlignMode::hold) align_.hold();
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
      telemetry_.ack(-1, -1, AAMSG_COMMAND_ACK_T_RESULT_REJECTED, AckReason::frame_too_long);
      continue;
    }
    const DecodedCommand decoded = decode_command(frame.data(), len, command_limits_);
    // A refusal costs nothing to run; a valid command beyond this cycle's queue is not run.
    if (decoded.accepted && run == kCommandsPerRun) {
      commands_busy_ = sat_inc(commands_busy_);
      telemetry_.ack(decoded.seq, decoded.kind, AAMSG_COMMAND_ACK_T_RESULT_BUSY, AckReason::busy);
      continue;
    }
    if (decoded.accepted) ++run;
    const AckReason refusal = decoded.accepted ? commands_.run(decoded.command) : decoded.reason;
    send_fault_events();  // a CLEAR_FAULT's, before its ack
    if (refusal != AckReason::none) ++commands_rejected_;
    // A GET_PARAM's or SET_PARAM's known parameter: its value in force (a refused SET's unchanged).
    const int16_t param = decoded.command.param_id;
    const AckParam about =
        param >= 0 ? AckParam{param, commands_.param_value(static_cast<ParamId>(param))} : AckParam{};
    telemetry_.ack(decoded.seq, decoded.kind,
                   refusal == AckReason::none ? AAMSG_COMMAND_ACK_T_RESULT_ACCEPTED : AAMSG_COMMAND_ACK_T_RESULT_REJECTED,
                   refusal, about);
  }
}

void Firmware::telemetry_task() {
  telemetry_.status({.motion = sequencer_.motion(),
                     .relay = relay_,
                     .servos = servos_,
                     .drive_mv = to_milli(volts_of(drive_)),
                     .tick_work_max_us = scheduler_.max_tick_us(),
                     .commands_rejected = commands_rejected_,
                     .commands_busy = commands_busy_,
                     .commands_lost = board_.commands.lost_frames(),
                     .align = align_,
                     .rsl = rsl_,
                     .faults = faults_,
                     .brake_released = brake_released(),
                     .param_store = commands_.param_store()});
}

}  // namespace aa::fw
