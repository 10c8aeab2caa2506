// The command handler's verdicts as the operator sees them: the firmware on a
// FakeBoard, commands in as command_t bytes, the ack's result and reason out.
#include "aa/fw/command_handler.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <string>

#include "aa/fw/config.hpp"
#include "aa/fw/firmware.hpp"
#include "aa/hal_testing/fakes.hpp"
#include "aamsg_command_ack_t.h"
#include "aamsg_command_t.h"

namespace aa::hal_testing {
namespace {

struct Ack {
  int32_t seq;
  int8_t result;
  std::string reason;
};

class Operator : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(firmware.init(fw::default_firmware_config()).ok()); }

  // Sends c and runs one command cycle (10 ticks); the ack it got.
  Ack send(aamsg_command_t c) {
    c.seq = ++seq_;
    std::array<uint8_t, hal::kMaxFrameBytes> buf{};
    const int len = aamsg_command_t_encode(buf.data(), 0, static_cast<int>(buf.size()), &c);
    fake.commands.queued.emplace_back(buf.begin(), buf.begin() + len);
    fake.telemetry.frames.clear();
    for (int i = 0; i < 10; ++i) {
      firmware.tick();
      fake.clock.advance();
    }
    for (const auto& f : fake.telemetry.frames) {
      if (f.value.channel != static_cast<uint8_t>(hal::Channel::command_ack)) continue;
      aamsg_command_ack_t a{};
      const auto& bytes = f.value.bytes;
      EXPECT_GT(aamsg_command_ack_t_decode(bytes.data(), 0, static_cast<int>(bytes.size()), &a), 0);
      Ack out{a.seq, a.result, a.reason};
      aamsg_command_ack_t_decode_cleanup(&a);
      return out;
    }
    ADD_FAILURE() << "no ack";
    return {};
  }
  static aamsg_command_t command(int8_t kind) {
    aamsg_command_t c{};
    c.kind = kind;
    return c;
  }

  static aamsg_command_t commission_to(int32_t q1_mdeg, int32_t q2_mdeg, int32_t radius_mdeg) {
    aamsg_command_t c = command(AAMSG_COMMAND_T_KIND_COMMISSION);
    c.q_mdeg[0] = q1_mdeg;
    c.q_mdeg[1] = q2_mdeg;
    c.radius_mdeg = radius_mdeg;
    return c;
  }

  FakeBoard fake;
  fw::Firmware firmware{fake.board};
  int32_t seq_ = 0;
};

TEST_F(Operator, AnAcceptedCommandHasNoReasonAndRuns) {
  aamsg_command_t go = command(AAMSG_COMMAND_T_KIND_GOTO);
  go.q_mdeg[0] = 2000;
  const Ack ack = send(go);
  EXPECT_EQ(ack.seq, 1);
  EXPECT_EQ(ack.result, AAMSG_COMMAND_ACK_T_RESULT_ACCEPTED);
  EXPECT_EQ(ack.reason, "");
  EXPECT_NE(firmware.motion(), fw::Motion::idle);
  EXPECT_EQ(send(command(AAMSG_COMMAND_T_KIND_STOP)).result, AAMSG_COMMAND_ACK_T_RESULT_ACCEPTED);
}

TEST_F(Operator, AJogPastTheSoftLimitIsRefusedWithItsReason) {
  aamsg_command_t jog = command(AAMSG_COMMAND_T_KIND_JOG);
  jog.axis = AAMSG_COMMAND_T_AXIS_Q2;
  jog.delta_mdeg = 45'000;  // 0 -> 45 deg: past the 44 deg soft limit
  const Ack ack = send(jog);
  EXPECT_EQ(ack.result, AAMSG_COMMAND_ACK_T_RESULT_REJECTED);
  EXPECT_EQ(ack.reason, "jog would pass the soft limit");
  EXPECT_EQ(firmware.commands_rejected(), 1u);
}

TEST_F(Operator, AtAPressedLimitOnlyMotionAwayFromItAndNoAlignment) {
  fake.limits.pressed = hal::kLimitQ1High;
  for (int i = 0; i < 50; ++i) {
    firmware.tick();
    fake.clock.advance();
  }
  ASSERT_NE(firmware.faults().active(), 0u);
  const Ack align = send(command(AAMSG_COMMAND_T_KIND_START_ALIGN));
  EXPECT_EQ(align.result, AAMSG_COMMAND_ACK_T_RESULT_REJECTED);
  EXPECT_EQ(align.reason, "fault active: no alignment until it clears");
  const Ack commission = send(commission_to(0, 0, 10'000));
  EXPECT_EQ(commission.result, AAMSG_COMMAND_ACK_T_RESULT_REJECTED);
  EXPECT_EQ(commission.reason, "fault active: no alignment until it clears");
  aamsg_command_t toward = command(AAMSG_COMMAND_T_KIND_GOTO);
  toward.q_mdeg[0] = 10'000;  // q1 up, into the pressed high switch
  const Ack refused = send(toward);
  EXPECT_EQ(refused.result, AAMSG_COMMAND_ACK_T_RESULT_REJECTED);
  EXPECT_EQ(refused.reason, "limit fault: only motion away from the limit");
  aamsg_command_t away = command(AAMSG_COMMAND_T_KIND_GOTO);
  away.q_mdeg[0] = -10'000;
  EXPECT_EQ(send(away).result, AAMSG_COMMAND_ACK_T_RESULT_ACCEPTED);
}

TEST_F(Operator, ACommissionSearchesAroundTheBearingAndABadOneChangesNothing) {
  const fw::AlignMode before = firmware.alignment().mode();
  // The default configuration's search radius is 32 deg.
  const Ack wide = send(commission_to(5'000, -3'000, 32'001));
  EXPECT_EQ(wide.result, AAMSG_COMMAND_ACK_T_RESULT_REJECTED);
  EXPECT_EQ(wide.reason, "search radius beyond the configured search_radius_mdeg");
  const Ack none = send(commission_to(5'000, -3'000, 0));
  EXPECT_EQ(none.reason, "search radius must be positive");
  const Ack beyond = send(commission_to(44'001, 0, 10'000));
  EXPECT_EQ(beyond.reason, "q1 bearing beyond the soft limit");
  EXPECT_EQ(firmware.alignment().mode(), before);
  EXPECT_EQ(firmware.alignment().status().alignments, 0u);
  const Ack ok = send(commission_to(5'000, -3'000, 20'000));
  EXPECT_EQ(ok.result, AAMSG_COMMAND_ACK_T_RESULT_ACCEPTED);
  EXPECT_EQ(ok.reason, "");
  EXPECT_EQ(firmware.alignment().mode(), fw::AlignMode::acquire);
  EXPECT_EQ(firmware.alignment().status().alignments, 1u);
}

}  // namespace
}  // namespace aa::hal_testing
