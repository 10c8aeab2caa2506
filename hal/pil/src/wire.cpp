#include "aa/hal_pil/wire.hpp"


namespace aa::hal_pil {

uint32_t crc32(const uint8_t* data, std::size_t len, uint32_t crc) {
  crc = ~crc;
  for (std::size_t i = 0; i < len; ++i) {
    crc ^= data[i];
    for (int bit = 0; bit < 8; ++bit) crc = (crc & 1u) != 0 ? (crc >> 1) ^ 0xEDB88320u : crc >> 1;
  }
  return ~crc;
}

void Writer::u8(uint8_t v) {
  if (len_ >= cap_) {
    ok_ = false;
    return;
  }
  buf_[len_++] = v;
}
void Writer::u16(uint16_t v) {
  u8(static_cast<uint8_t>(v & 0xFFu));
  u8(static_cast<uint8_t>(v >> 8));
}
void Writer::u32(uint32_t v) {
  u16(static_cast<uint16_t>(v & 0xFFFFu));
  u16(static_cast<uint16_t>(v >> 16));
}
void Writer::bytes(const uint8_t* src, std::size_t len) {
  for (std::size_t i = 0; i < len; ++i) u8(src[i]);
}

uint8_t Reader::u8() {
  if (pos_ >= len_) {
    ok_ = false;
    return 0;
  }
  return buf_[pos_++];
}
uint16_t Reader::u16() {
  const uint16_t lo = u8();
  return static_cast<uint16_t>(lo | (uint16_t{u8()} << 8));
}
uint32_t Reader::u32() {
  const uint32_t lo = u16();
  return lo | (uint32_t{u16()} << 16);
}

namespace {

void put_status(Writer& w, hal::Status s) { w.u8(static_cast<uint8_t>(s)); }
hal::Status get_status(Reader& r) { return static_cast<hal::Status>(static_cast<int8_t>(r.u8())); }

}  // namespace

namespace {

bool same_encoders(const Sensors& a, const Sensors& b) {
  return a.encoder_counts[0] == b.encoder_counts[0] && a.encoder_counts[1] == b.encoder_counts[1] &&
         a.encoder_status[0] == b.encoder_status[0] && a.encoder_status[1] == b.encoder_status[1];
}
bool same_rsl(const Sensors& a, const Sensors& b) {
  return a.rsl_code == b.rsl_code && a.rsl_seq == b.rsl_seq && a.rsl_status == b.rsl_status;
}
bool same_probe(const Probe& a, const Probe& b) {
  return a.align_mode == b.align_mode && a.flags == b.flags && a.target_raw[0] == b.target_raw[0] &&
         a.target_raw[1] == b.target_raw[1] && a.alignments == b.alignments;
}
bool same_status(const Actuators& a, const Actuators& b) {
  return a.command_slots_free == b.command_slots_free && a.rx_errors == b.rx_errors && a.commands_lost == b.commands_lost;
}

}  // namespace

void put(Writer& w, const Sensors& s, const Sensors& before, uint8_t flags) {
  const bool full = (flags & kSensorsFull) != 0;
  uint8_t present = flags & (kSensorsFull | kSensorsFullReply);
  if (full || s.ticks != before.ticks + 1u) present |= kHasTicks;
  if (full || !same_encoders(s, before)) present |= kHasEncoders;
  if (full || !same_rsl(s, before)) present |= kHasRsl;
  if (full || s.relay_contact != before.relay_contact || s.limits_pressed != before.limits_pressed) present |= kHasSwitches;
  if (full || s.commands_lost != before.commands_lost) present |= kHasCommandsLost;
  if (full || s.telemetry_room != before.telemetry_room) present |= kHasTelemetryRoom;
  if (full || s.overrun_extra_us != before.overrun_extra_us) present |= kHasOverrun;
  w.u8(present);
  if ((present & kHasTicks) != 0) w.u32(s.ticks);
  if ((present & kHasEncoders) != 0) {
    for (int32_t c : s.encoder_counts) w.i32(c);
    for (hal::Status st : s.encoder_status) put_status(w, st);
  }
  if ((present & kHasRsl) != 0) {
    w.u16(s.rsl_code);
    w.u32(s.rsl_seq);
    put_status(w, s.rsl_status);
  }
  if ((present & kHasSwitches) != 0) {
    w.u8(static_cast<uint8_t>(s.relay_contact));
    w.u8(s.limits_pressed);
  }
  if ((present & kHasCommandsLost) != 0) w.u32(s.commands_lost);
  if ((present & kHasTelemetryRoom) != 0) w.u16(s.telemetry_room);
  if ((present & kHasOverrun) != 0) w.u32(s.overrun_extra_us);
  if (full) w.u8(static_cast<uint8_t>(s.reset_cause));
}

Sensors get_sensors(Reader& r, const Sensors& before, uint8_t& flags) {
  Sensors s = before;
  s.ticks = before.ticks + 1u;
  const uint8_t present = r.u8();
  flags = present & (kSensorsFull | kSensorsFullReply);
  if ((present & kHasTicks) != 0) s.ticks = r.u32();
  if ((present & kHasEncoders) != 0) {
    for (int32_t& c : s.encoder_counts) c = r.i32();
    for (hal::Status& st : s.encoder_status) st = get_status(r);
  }
  if ((present & kHasRsl) != 0) {
    s.rsl_code = r.u16();
    s.rsl_seq = r.u32();
    s.rsl_status = get_status(r);
  }
  if ((present & kHasSwitches) != 0) {
    s.relay_contact = static_cast<hal::RelayContact>(r.u8());
    s.limits_pressed = r.u8();
  }
  if ((present & kHasCommandsLost) != 0) s.commands_lost = r.u32();
  if ((present & kHasTelemetryRoom) != 0) s.telemetry_room = r.u16();
  if ((present & kHasOverrun) != 0) s.overrun_extra_us = r.u32();
  if ((present & kSensorsFull) != 0) s.reset_cause = static_cast<hal::ResetCause>(r.u8());
  return s;
}

void put(Writer& w, const Actuators& a, const Actuators& before, bool full) {
  uint8_t present = a.written;  // kWrote*, kKickedWatchdog
  if (a.telemetry_frames != 0) present |= kHasTelemetryFrames;
  if (full || !same_status(a, before)) present |= kHasLinkStatus;
  if (full || !same_probe(a.probe, before.probe)) present |= kHasProbe;
  if (full || a.cycles_per_us != before.cycles_per_us) present |= kHasCyclesPerUs;
  w.u8(present);
  if ((present & kWroteBridge) != 0) {
    w.u8(a.bridge_mode);
    w.u16(a.bridge_duty_q15);
  }
  if ((present & kWroteCoil) != 0) w.u8(a.coil);
  if ((present & kWroteBrake) != 0) w.u8(a.brake_released);
  if ((present & kHasTelemetryFrames) != 0) w.u16(a.telemetry_frames);
  if ((present & kHasLinkStatus) != 0) {
    w.u8(a.command_slots_free);
    w.u32(a.rx_errors);
    w.u32(a.commands_lost);
  }
  if ((present & kHasProbe) != 0) {
    w.u8(static_cast<uint8_t>(a.probe.align_mode));
    w.u8(a.probe.flags);
    for (int32_t t : a.probe.target_raw) w.i32(t);
    w.u32(a.probe.alignments);
  }
  if ((present & kHasCyclesPerUs) != 0) w.u32(a.cycles_per_us);
  w.u8(a.tasks_ran);
  for (std::size_t i = 0; i < kTaskSlots; ++i) {
    if ((a.tasks_ran & (1u << i)) != 0) w.u32(a.task_cycles[i]);  // only the tasks that ran: most ticks run one
  }
}

Actuators get_actuators(Reader& r, const Actuators& before) {
  Actuators a;
  a.command_slots_free = before.command_slots_free;
  a.rx_errors = before.rx_errors;
  a.commands_lost = before.commands_lost;
  a.probe = before.probe;
  a.cycles_per_us = before.cycles_per_us;
  const uint8_t present = r.u8();
  a.written = present & (kWroteBridge | kWroteCoil | kWroteBrake | kKickedWatchdog);
  if ((present & kWroteBridge) != 0) {
    a.bridge_mode = r.u8();
    a.bridge_duty_q15 = r.u16();
  }
  if ((present & kWroteCoil) != 0) a.coil = r.u8();
  if ((present & kWroteBrake) != 0) a.brake_released = r.u8();
  if ((present & kHasTelemetryFrames) != 0) a.telemetry_frames = r.u16();
  if ((present & kHasLinkStatus) != 0) {
    a.command_slots_free = r.u8();
    a.rx_errors = r.u32();
    a.commands_lost = r.u32();
  }
  if ((present & kHasProbe) != 0) {
    a.probe.align_mode = static_cast<int8_t>(r.u8());
    a.probe.flags = r.u8();
    for (int32_t& t : a.probe.target_raw) t = r.i32();
    a.probe.alignments = r.u32();
  }
  if ((present & kHasCyclesPerUs) != 0) a.cycles_per_us = r.u32();
  a.tasks_ran = r.u8();
  for (std::size_t i = 0; i < kTaskSlots; ++i) {
    if ((a.tasks_ran & (1u << i)) != 0) a.task_cycles[i] = r.u32();
  }
  return a;
}

std::size_t encode(MessageType type, uint16_t seq, const uint8_t* payload, std::size_t len, uint8_t* out) {
  if (len > kMaxPayloadBytes) len = 0;  // callers stay within it; never write past out
  Writer w(out, kMaxMessageBytes);
  w.u8(kSync0);
  w.u8(kSync1);
  w.u8(static_cast<uint8_t>(type));
  w.u16(seq);
  w.u16(static_cast<uint16_t>(len));
  w.bytes(payload, len);
  w.u32(crc32(out + 2, w.size() - 2));
  return w.size();
}

bool FrameReader::push(uint8_t byte) {
  switch (state_) {
    case State::sync0:
      if (byte == kSync0) state_ = State::sync1;
      return false;
    case State::sync1:
      if (byte == kSync1) {
        state_ = State::header;
        have_ = 0;
      } else if (byte != kSync0) {
        state_ = State::sync0;
      }
      return false;
    case State::header:
      buf_[have_++] = byte;
      if (have_ < kHeaderBytes - 2) return false;
      need_ = static_cast<std::size_t>(buf_[3] | (buf_[4] << 8));
      if (need_ > kMaxPayloadBytes) {
        ++errors_;
        state_ = State::sync0;
        return false;
      }
      need_ += kHeaderBytes - 2 + kCrcBytes;
      state_ = State::body;
      return false;
    case State::body: {
      buf_[have_++] = byte;
      if (have_ < need_) return false;
      state_ = State::sync0;
      const std::size_t body = need_ - kCrcBytes;
      Reader crc_reader(buf_ + body, kCrcBytes);
      if (crc_reader.u32() != crc32(buf_, body)) {
        ++errors_;
        return false;
      }
      message_ = {static_cast<MessageType>(buf_[0]), static_cast<uint16_t>(buf_[1] | (buf_[2] << 8)),
                  buf_ + kHeaderBytes - 2, body - (kHeaderBytes - 2)};
      return true;
    }
  }
  return false;
}

}  // namespace aa::hal_pil
