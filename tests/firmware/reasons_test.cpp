// The reason codes (issue 13, flash): the firmware sends a code and an empty
// text, the host board fills the text from the one list of codes, and every
// list's texts are distinct, so a code names one reason.
#include "aa/fw/reasons.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "aa/ground/reason_text.hpp"
#include "aa/fw/telemetry_encoder.hpp"
#include "aa/hal/channels.hpp"
#include "aa/hal_testing/fakes.hpp"
#include "aamsg/align_event_t.hpp"
#include "aamsg/command_ack_t.hpp"
#include "aamsg/fault_event_t.hpp"

namespace aa::fw {
namespace {

// The bytes as the firmware sends them: a port that only records (no host board's filling).
class RawPort final : public hal::TelemetryPort {
 public:
  hal::Status send(uint8_t channel, const uint8_t* data, std::size_t len) override {
    frames.push_back({channel, std::vector<uint8_t>(data, data + len)});
    return hal::Status::ok;
  }
  std::size_t room_frames() const override { return 64; }
  struct Frame {
    uint8_t channel;
    std::vector<uint8_t> bytes;
  };
  std::vector<Frame> frames;
};

template <typename Message>
Message decoded(const std::vector<uint8_t>& bytes) {
  Message m;
  EXPECT_EQ(m.decode(bytes.data(), 0, static_cast<int>(bytes.size())), static_cast<int>(bytes.size()));
  return m;
}

TEST(Reasons, TheFirmwareSendsTheCodeAndNoText) {
  hal_testing::FakeClock clock;
  RawPort port;
  TelemetryEncoder encoder(port, clock);
  encoder.ack(7, 2, aamsg::command_ack_t::RESULT_BUSY, AckReason::busy);
  encoder.align_event({AlignMode::monitor, AlignMode::verify, AlignReason::sudden_deep_drop}, -8000, {1, 2});
  FaultMonitor::Event fault{};
  fault.kind = FaultKind::relay;
  fault.raised = true;
  encoder.fault_event(fault);
  ASSERT_EQ(port.frames.size(), 3u);

  auto ack = decoded<aamsg::command_ack_t>(port.frames[0].bytes);
  EXPECT_EQ(ack.reason_code, static_cast<int16_t>(AckReason::busy));
  EXPECT_EQ(ack.reason, "");
  auto event = decoded<aamsg::align_event_t>(port.frames[1].bytes);
  EXPECT_EQ(event.reason_code, static_cast<int16_t>(AlignReason::sudden_deep_drop));
  EXPECT_EQ(event.reason, "");
  auto fault_event = decoded<aamsg::fault_event_t>(port.frames[2].bytes);
  EXPECT_EQ(fault_event.reason, "");

  // The host board's filling gives the texts an operator has always read.
  for (RawPort::Frame& f : port.frames) ASSERT_TRUE(fill_reason_text(f.channel, f.bytes));
  ack = decoded<aamsg::command_ack_t>(port.frames[0].bytes);
  EXPECT_EQ(ack.reason, "busy: command queue full, send it again");
  EXPECT_EQ(ack.reason_code, static_cast<int16_t>(AckReason::busy));
  EXPECT_EQ(ack.seq, 7);
  event = decoded<aamsg::align_event_t>(port.frames[1].bytes);
  EXPECT_EQ(event.reason, "sudden deep drop: probing the beam's shape");
  EXPECT_EQ(event.rsl_cdbm, -8000);
  EXPECT_EQ(event.q_mdeg[1], 2);
  fault_event = decoded<aamsg::fault_event_t>(port.frames[2].bytes);
  EXPECT_EQ(fault_event.reason, "relay");
  EXPECT_EQ(fault_event.kind, static_cast<int8_t>(FaultKind::relay));
}

TEST(Reasons, AnAcceptedAckAndOtherRecordsStayAsSent) {
  aamsg::command_ack_t ack{};
  ack.seq = 3;
  std::vector<uint8_t> bytes(static_cast<std::size_t>(ack.getEncodedSize()));
  ack.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  const std::vector<uint8_t> sent = bytes;
  ASSERT_TRUE(fill_reason_text(static_cast<uint8_t>(hal::Channel::command_ack), bytes));
  EXPECT_EQ(bytes, sent);
  ASSERT_TRUE(fill_reason_text(static_cast<uint8_t>(hal::Channel::servo_status), bytes));
  EXPECT_EQ(bytes, sent);
  // Not its channel's type: left alone, and said so.
  std::vector<uint8_t> junk = {1, 2, 3};
  EXPECT_FALSE(fill_reason_text(static_cast<uint8_t>(hal::Channel::align_event), junk));
  EXPECT_EQ(junk, (std::vector<uint8_t>{1, 2, 3}));
}

template <typename Reason>
void expect_distinct_texts(std::size_t count, const char* list) {
  std::set<std::string> texts;
  for (std::size_t i = 1; i < count; ++i) {
    const std::string text = reason_text(static_cast<Reason>(i));
    EXPECT_FALSE(text.empty()) << list << " code " << i;
    EXPECT_TRUE(texts.insert(text).second) << list << " code " << i << " repeats \"" << text << "\"";
  }
  EXPECT_STREQ(reason_text(static_cast<Reason>(count)), "") << list << ": a code beyond the list (a newer image)";
}

TEST(Reasons, EveryCodeHasItsOwnText) {
  expect_distinct_texts<AlignReason>(align_reason_count(), "AlignReason");
  expect_distinct_texts<AckReason>(ack_reason_count(), "AckReason");
  expect_distinct_texts<ConfigPart>(config_part_count(), "ConfigPart");
  expect_distinct_texts<ConfigField>(config_field_count(), "ConfigField");
  expect_distinct_texts<ConfigWhy>(config_why_count(), "ConfigWhy");
  EXPECT_STREQ(reason_text(AckReason::none), "");
  EXPECT_STREQ(reason_text(AlignReason::none), "");
  // The codes fit the records' fields and the PIL link's bytes.
  EXPECT_LE(align_reason_count(), 256u);
  EXPECT_LE(ack_reason_count(), 256u);
  EXPECT_LE(config_field_count(), 256u);
}

TEST(Reasons, ARefusedConfigurationReadsAsBefore) {
  const ConfigError e = in_part(ConfigPart::servo1, check_range(ConfigField::encoder_gear_load_teeth, 20000, 1, 10000));
  EXPECT_EQ(config_key(e), "servo[1].encoder.gear_load_teeth");
  EXPECT_STREQ(reason_text(e.reason), "is above the firmware's maximum");
  EXPECT_EQ(e.value, 20000);
  EXPECT_EQ(e.limit, 10000);
  ParamId id{};
  ASSERT_TRUE(find_param("servo[1]", "kp_mv_per_deg", id));
  EXPECT_EQ(id, ParamId::q2_kp);
  EXPECT_EQ(param_key(ParamId::hold), "rsl.hold_ms");
}

}  // namespace
}  // namespace aa::fw
