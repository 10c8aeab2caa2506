// The processor-in-the-loop link's wire format (hal/pil, docs/pil.md): the
// CRC, the field layouts both ends share, and the reader's loss detection.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "aa/hal_pil/wire.hpp"

namespace aa::hal_pil {
namespace {

TEST(PilWire, Crc32IsIeee8023) {
  const char* check = "123456789";
  EXPECT_EQ(crc32(reinterpret_cast<const uint8_t*>(check), std::strlen(check)), 0xCBF43926u);
}

TEST(PilWire, SensorsRoundTripInTheirDocumentedSize) {
  Sensors s;
  s.ticks = 0xFFFFFFF0u;
  s.encoder_counts[0] = -123456;
  s.encoder_counts[1] = 0x7FFFFFFF;
  s.encoder_status[1] = hal::Status::io_error;
  s.rsl_code = 4095;
  s.rsl_seq = 77;
  s.rsl_status = hal::Status::no_data;
  s.relay_contact = hal::RelayContact::open;
  s.limits_pressed = 0x5;
  s.commands_lost = 3;
  s.telemetry_room = 256;
  s.overrun_extra_us = 900;
  s.reset_cause = hal::ResetCause::watchdog;
  uint8_t buf[64];
  Writer w(buf, sizeof buf);
  put(w, s, Sensors{}, kSensorsFull);
  ASSERT_EQ(w.size(), kFullSensorsBytes);
  Reader r(buf, w.size());
  uint8_t flags = 0;
  const Sensors t = get_sensors(r, Sensors{}, flags);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(flags, kSensorsFull);
  EXPECT_EQ(t.ticks, s.ticks);
  EXPECT_EQ(t.encoder_counts[0], -123456);
  EXPECT_EQ(t.encoder_counts[1], 0x7FFFFFFF);
  EXPECT_EQ(t.encoder_status[0], hal::Status::ok);
  EXPECT_EQ(t.encoder_status[1], hal::Status::io_error);
  EXPECT_EQ(t.rsl_code, 4095);
  EXPECT_EQ(t.rsl_seq, 77u);
  EXPECT_EQ(t.rsl_status, hal::Status::no_data);
  EXPECT_EQ(t.relay_contact, hal::RelayContact::open);
  EXPECT_EQ(t.limits_pressed, 0x5);
  EXPECT_EQ(t.commands_lost, 3u);
  EXPECT_EQ(t.telemetry_room, 256);
  EXPECT_EQ(t.overrun_extra_us, 900u);
  EXPECT_EQ(t.reset_cause, hal::ResetCause::watchdog);
  // Little-endian on the wire: after the bits, the first field's low byte first.
  EXPECT_EQ(buf[1], 0xF0);
  EXPECT_EQ(buf[4], 0xFF);
}

TEST(PilWire, ATickAtRestCarriesNoField) {
  Sensors before;
  before.ticks = 41;
  before.encoder_counts[0] = 5;
  before.rsl_seq = 9;
  before.reset_cause = hal::ResetCause::brownout;
  Sensors now = before;
  now.ticks = 42;
  uint8_t buf[64];
  Writer w(buf, sizeof buf);
  put(w, now, before, 0);
  ASSERT_EQ(w.size(), 1u);
  Reader r(buf, w.size());
  uint8_t flags = 0xFF;
  const Sensors t = get_sensors(r, before, flags);
  EXPECT_EQ(flags, 0);
  EXPECT_EQ(t.ticks, 42u);
  EXPECT_EQ(t.encoder_counts[0], 5);
  EXPECT_EQ(t.rsl_seq, 9u);
  EXPECT_EQ(t.reset_cause, hal::ResetCause::brownout);

  // A moved encoder and a tick skipped (a lost request): only those go.
  now.encoder_counts[1] = -3;
  now.ticks = 44;
  Writer w2(buf, sizeof buf);
  put(w2, now, before, 0);
  EXPECT_EQ(w2.size(), 1u + 4u + 10u);
  Reader r2(buf, w2.size());
  const Sensors t2 = get_sensors(r2, before, flags);
  EXPECT_EQ(t2.ticks, 44u);
  EXPECT_EQ(t2.encoder_counts[1], -3);
  EXPECT_EQ(t2.encoder_counts[0], 5);
}

TEST(PilWire, ActuatorsCarryOnlyTheTasksThatRan) {
  Actuators a;
  a.written = kWroteBridge | kKickedWatchdog;
  a.bridge_mode = 2;
  a.bridge_duty_q15 = 32768;
  a.command_slots_free = 8;
  a.telemetry_frames = 3;
  a.probe.align_mode = 3;
  a.probe.flags = kProbeFade | (kProbeWantsDrive << 1);
  a.probe.target_raw[0] = -65536;
  a.probe.alignments = 2;
  a.tasks_ran = 0b1001;  // servo and telemetry
  a.task_cycles[0] = 74;
  a.task_cycles[1] = 999;  // did not run: not sent
  a.task_cycles[3] = 91;
  a.cycles_per_us = 25;
  uint8_t buf[128];
  Writer w(buf, sizeof buf);
  put(w, a, Actuators{}, true);
  // bits, bridge 3, telemetry 2, link status 9, probe 14, rate 4, tasks 1 + 2 x 4
  ASSERT_EQ(w.size(), 1u + 3 + 2 + 9 + 14 + 4 + 1 + 8);
  Reader r(buf, w.size());
  const Actuators b = get_actuators(r, Actuators{});
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.remaining(), 0u);
  EXPECT_EQ(b.written, a.written);
  EXPECT_EQ(b.bridge_duty_q15, 32768);
  EXPECT_EQ(b.probe.flags, a.probe.flags);
  EXPECT_EQ(b.probe.target_raw[0], -65536);
  EXPECT_EQ(b.task_cycles[0], 74u);
  EXPECT_EQ(b.task_cycles[1], 0u);
  EXPECT_EQ(b.task_cycles[3], 91u);
  EXPECT_EQ(b.cycles_per_us, 25u);

  // The next reply, nothing new but the servo's work: the groups kept.
  Actuators next = a;
  next.written = 0;
  next.telemetry_frames = 0;
  next.tasks_ran = 1;
  Writer w2(buf, sizeof buf);
  put(w2, next, a, false);
  ASSERT_EQ(w2.size(), 1u + 1 + 4);
  Reader r2(buf, w2.size());
  const Actuators c = get_actuators(r2, b);
  EXPECT_EQ(c.written, 0);
  EXPECT_EQ(c.probe.target_raw[0], -65536);
  EXPECT_EQ(c.command_slots_free, 8);
  EXPECT_EQ(c.cycles_per_us, 25u);
  EXPECT_EQ(c.task_cycles[0], 74u);
}

TEST(PilWire, ReaderPastTheEndReadsZerosAndSaysSo) {
  const uint8_t two[2] = {1, 2};
  Reader r(two, sizeof two);
  EXPECT_EQ(r.u32(), 0x0201u);
  EXPECT_FALSE(r.ok());
}

std::vector<uint8_t> message(MessageType type, uint16_t seq, std::vector<uint8_t> payload) {
  std::vector<uint8_t> out(kMaxMessageBytes);
  out.resize(encode(type, seq, payload.data(), payload.size(), out.data()));
  return out;
}

// Feeds bytes; returns the messages completed, as (type, seq, payload).
struct Got {
  MessageType type;
  uint16_t seq;
  std::vector<uint8_t> payload;
};
std::vector<Got> feed(FrameReader& reader, const std::vector<uint8_t>& bytes) {
  std::vector<Got> got;
  for (uint8_t b : bytes) {
    if (reader.push(b)) {
      const auto& m = reader.message();
      got.push_back({m.type, m.seq, std::vector<uint8_t>(m.payload, m.payload + m.len)});
    }
  }
  return got;
}

TEST(PilWire, FrameReaderFindsAMessageAfterNoise) {
  FrameReader reader;
  std::vector<uint8_t> bytes = {0x00, 0xA5, 0x13, 0x5A, 0xA5};  // noise, half a sync pair among it
  const auto m = message(MessageType::tick, 0xBEEF, {1, 2, 3});
  bytes.insert(bytes.end(), m.begin(), m.end());
  const auto got = feed(reader, bytes);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].type, MessageType::tick);
  EXPECT_EQ(got[0].seq, 0xBEEF);
  EXPECT_EQ(got[0].payload, (std::vector<uint8_t>{1, 2, 3}));
  EXPECT_EQ(reader.errors(), 0u);
}

TEST(PilWire, AFlippedBitIsCountedAndTheNextMessageStillArrives) {
  FrameReader reader;
  auto bad = message(MessageType::tick, 1, {9, 9, 9, 9});
  bad[kHeaderBytes + 1] ^= 0x10;
  const auto good = message(MessageType::tick, 2, {7});
  std::vector<uint8_t> bytes = bad;
  bytes.insert(bytes.end(), good.begin(), good.end());
  const auto got = feed(reader, bytes);
  EXPECT_EQ(reader.errors(), 1u);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].seq, 2);
}

TEST(PilWire, AnImpossibleLengthIsCountedNotAwaited) {
  FrameReader reader;
  // len = 0xFFFF > kMaxPayloadBytes: the reader gives up on it at once.
  const std::vector<uint8_t> bytes = {kSync0, kSync1, 0x03, 0x00, 0x00, 0xFF, 0xFF};
  EXPECT_TRUE(feed(reader, bytes).empty());
  EXPECT_EQ(reader.errors(), 1u);
  const auto good = message(MessageType::actuators, 5, {});
  EXPECT_EQ(feed(reader, good).size(), 1u);
}

}  // namespace
}  // namespace aa::hal_pil
