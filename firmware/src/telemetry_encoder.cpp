#include "aa/fw/telemetry_encoder.hpp"

#include <algorithm>
#include <array>

#include "aa/fw/lcm_record.hpp"
#include "aa/hal/channels.hpp"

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

// Encodes one LCM record (lcm_record.hpp: lcm-gen's bytes) and sends it on channel.
template <typename Message>
void send_record(hal::TelemetryPort& port, hal::Channel channel, const Message& message) {
  std::array<uint8_t, hal::kMaxFrameBytes> buffer;  // not cleared: the encoder writes every byte it counts
  const int len = lcm_encode(buffer.data(), static_cast<int>(buffer.size()), message);
  if (len > 0) port.send(static_cast<uint8_t>(channel), buffer.data(), static_cast<std::size_t>(len));
}

// The records' int32 counters: a saturated uint32 count, capped at INT32_MAX.
int32_t count32(uint32_t n) { return static_cast<int32_t>(std::min<uint32_t>(n, 0x7FFFFFFF)); }

// The records' reason text: empty on the wire, the host fills it from the
// code (aa/fw/reasons.hpp, aa/ground/reason_text.hpp). The encoder only reads it
// (lcm-gen's structs hold a char*).
char* no_text() { return const_cast<char*>(""); }

}  // namespace

void TelemetryEncoder::ack(int32_t seq, int8_t kind, int8_t result, AckReason reason, const AckParam& param) {
  aamsg_command_ack_t ack{};
  ack.utime = int64_t{clock_.ticks()} * 1000;
  ack.seq = seq;
  ack.kind = kind;
  ack.result = result;
  ack.reason_code = reason_code(reason);
  ack.reason = no_text();
  ack.param_id = param.id;
  ack.param_value = param.value;
  send_record(port_, hal::Channel::command_ack, ack);
}

void TelemetryEncoder::align_event(const AlignmentSupervisor::Event& event, int32_t rsl_cdbm,
                                   const int32_t (&q_mdeg)[hal::kAxisCount]) {
  aamsg_align_event_t e{};
  e.utime = int64_t{clock_.ticks()} * 1000;
  e.from_mode = static_cast<int8_t>(event.from);
  e.to_mode = static_cast<int8_t>(event.to);
  e.rsl_cdbm = rsl_cdbm;
  e.q_mdeg[0] = q_mdeg[0];
  e.q_mdeg[1] = q_mdeg[1];
  e.reason_code = reason_code(event.reason);
  e.reason = no_text();
  send_record(port_, hal::Channel::align_event, e);
}

void TelemetryEncoder::fault_event(const FaultMonitor::Event& event) {
  aamsg_fault_event_t e{};
  e.utime = int64_t{event.tick} * 1000;
  e.kind = static_cast<int8_t>(event.kind);
  e.raised = event.raised ? 1 : 0;
  e.axis = event.axis;
  e.detail = static_cast<int8_t>(event.detail);
  e.active_mask = static_cast<int32_t>(event.active_mask);
  e.reason = no_text();  // the host writes fault_name(kind)
  send_record(port_, hal::Channel::fault_event, e);
}

void TelemetryEncoder::status(const Status& in) {
  aamsg_servo_status_t s{};
  s.utime = int64_t{clock_.ticks()} * 1000;
  s.motion = static_cast<int8_t>(in.motion);
  s.relay_state = static_cast<int8_t>(in.relay.state());
  s.relay_axis = static_cast<int8_t>(in.relay.selected());
  s.relay_fault = static_cast<int8_t>(in.relay.fault());
  s.relay_switches = static_cast<int32_t>(in.relay.switches());
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
    const AxisServo& servo = in.servos[i];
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
  s.drive_mv = in.drive_mv;
  s.tick_work_max_us = static_cast<int32_t>(in.tick_work_max_us);
  s.commands_rejected = count32(in.commands_rejected);
  s.commands_busy = count32(in.commands_busy);
  s.commands_lost = count32(in.commands_lost);
  s.param_store = static_cast<int8_t>(in.param_store);
  send_record(port_, hal::Channel::servo_status, s);
  const AlignmentSupervisor::Status a = in.align.status();
  aamsg_align_status_t m{};
  m.utime = s.utime;
  m.mode = static_cast<int8_t>(a.mode);
  m.alarm = in.rsl.alarm() ? 1 : 0;
  m.fade = a.fade ? 1 : 0;
  m.beyond_mount = a.beyond_mount ? 1 : 0;
  m.rsl_below_range = in.rsl.below_range() ? 1 : 0;
  m.reference_measured = a.reference_measured ? 1 : 0;
  m.noise_cdb = in.align.noise_cdb();
  m.rsl_cdbm = in.rsl.filtered_cdbm();
  m.rsl_expected_cdbm = in.rsl.config().expected_rsl_cdbm;
  m.alarm_margin_cdb = in.rsl.config().alarm_margin_cdb;
  m.best_rsl_cdbm = a.best_cdbm;
  for (std::size_t i = 0; i < hal::kAxisCount; ++i) {
    m.best_q_mdeg[i] = a.best_q_mdeg[i];
    m.last_good_q_mdeg[i] = a.last_good_q_mdeg[i];
  }
  m.alignments = static_cast<int32_t>(a.alignments);
  m.search_legs = static_cast<int32_t>(a.search_legs);
  send_record(port_, hal::Channel::align_status, m);
  fault_status(in.faults, in.brake_released);
}

void TelemetryEncoder::fault_status(const FaultMonitor& faults, bool brake_released) {
  aamsg_fault_status_t f{};
  static_assert(sizeof f.raised / sizeof f.raised[0] == kFaultKinds, "fault_status_t has one slot per FaultKind");
  f.utime = int64_t{clock_.ticks()} * 1000;
  f.active_mask = static_cast<int32_t>(faults.active());
  f.latched_mask = static_cast<int32_t>(faults.active() & kLatchedFaults);
  f.brake_released = brake_released ? 1 : 0;
  for (std::size_t k = 0; k < kFaultKinds; ++k) {
    const FaultMonitor::Record& r = faults.record(static_cast<FaultKind>(k));
    f.raised[k] = count32(r.raised);
    f.last_raised_ms[k] = r.raised == 0 ? -1 : static_cast<int32_t>(r.last_tick & 0x7FFFFFFF);
    f.axis[k] = r.axis;
    f.detail[k] = static_cast<int8_t>(r.detail);
  }
  send_record(port_, hal::Channel::fault_status, f);
}

}  // namespace aa::fw
