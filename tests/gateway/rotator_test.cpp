// What each rotctld request does to the mount: the command sent (or the
// refusal), from the telemetry at hand.
#include "aa/gw/rotator.hpp"

#include <gtest/gtest.h>

namespace aa::gw {
namespace {

using namespace std::chrono_literals;
using A = aamsg::align_status_t;
using C = aamsg::command_t;

struct RotatorTest : ::testing::Test {
  MountView mount;
  RotatorConfig config;
  SteadyClock::time_point t0 = SteadyClock::time_point{} + 100s;

  void SetUp() override {
    aamsg::servo_status_t servo{};
    servo.position_mdeg[0] = 10'004;
    servo.position_mdeg[1] = -4'996;
    servo.target_mdeg[0] = 10'000;
    servo.target_mdeg[1] = -5'000;
    mount.servo.set(servo, t0);
    aamsg::align_status_t align{};
    align.mode = A::MODE_MONITOR;
    align.last_good_q_mdeg[0] = 1'250;
    align.last_good_q_mdeg[1] = -750;
    mount.align.set(align, t0);
  }
  Plan plan(std::string_view line, SteadyClock::time_point now) {
    const ParseResult r = parse_request(line);
    EXPECT_EQ(r.status, ParseStatus::ok) << line;
    return plan_request(r.request, mount, config, now);
  }
  Plan plan(std::string_view line) { return plan(line, t0 + 10ms); }
  void set_mode(int8_t mode) {
    aamsg::align_status_t align = *mount.align.message;
    align.mode = mode;
    mount.align.set(align, t0);
  }
};

TEST_F(RotatorTest, GetPosIsTheEncoderAnglesWithTwoDecimals) {
  const Plan p = plan("p");
  ASSERT_TRUE(p.reply);
  EXPECT_FALSE(p.command);
  EXPECT_EQ(p.reply->fields[0].value, "10.00");
  EXPECT_EQ(p.reply->fields[1].value, "-5.00");
}

TEST_F(RotatorTest, StaleOrMissingTelemetryIsNotAvailable) {
  const Plan p = plan("p", t0 + 1500ms);
  ASSERT_TRUE(p.reply);
  EXPECT_EQ(p.reply->code, Rprt::not_available);
  EXPECT_EQ(plan("P 1 1", t0 + 1500ms).reply->code, Rprt::not_available);
  MountView empty;
  const ParseResult r = parse_request("p");
  EXPECT_EQ(plan_request(r.request, empty, config, t0).reply->code, Rprt::not_available);
}

TEST_F(RotatorTest, SetPosIsAGotoInMillidegrees) {
  const Plan p = plan("P 10,5 -5.0004");
  ASSERT_TRUE(p.command);
  EXPECT_FALSE(p.reply);
  EXPECT_EQ(p.command->kind, int8_t{C::KIND_GOTO});
  EXPECT_EQ(p.command->q_mdeg[0], 10'500);
  EXPECT_EQ(p.command->q_mdeg[1], -5'000);
}

TEST_F(RotatorTest, SetPosBeyondTheSoftLimitIsInvalidAndNotSent) {
  EXPECT_TRUE(plan("P 44 -44").command);
  for (const char* line : {"P 44.001 0", "P 0 -44.001", "P 1e300 0", "P -1e300 0", "P 0 99999999999"}) {
    const Plan p = plan(line);
    EXPECT_FALSE(p.command) << line;
    ASSERT_TRUE(p.reply) << line;
    EXPECT_EQ(p.reply->code, Rprt::invalid_parameter) << line;
  }
}

TEST_F(RotatorTest, MovesAreRejectedWhileAnAlignmentRunsStopIsNot) {
  for (int8_t mode : {A::MODE_VERIFY, A::MODE_ACQUIRE, A::MODE_PEAK}) {
    set_mode(mode);
    for (const char* line : {"P 1 1", "M 8 50", "K"}) {
      const Plan p = plan(line);
      ASSERT_TRUE(p.reply) << line;
      EXPECT_EQ(p.reply->code, Rprt::rejected) << line;
    }
    const Plan stop = plan("S");
    ASSERT_TRUE(stop.command);
    EXPECT_EQ(stop.command->kind, int8_t{C::KIND_STOP});
  }
  for (int8_t mode : {A::MODE_MONITOR, A::MODE_HOLD, A::MODE_MANUAL, A::MODE_PARKED, A::MODE_FAULT}) {
    set_mode(mode);
    EXPECT_TRUE(plan("P 1 1").command) << int{mode};  // the firmware judges faults itself
  }
}

TEST_F(RotatorTest, MoveJogsOneAxisToItsSoftLimitFromTheTarget) {
  struct Case {
    const char* line;
    int8_t axis;
    int32_t delta_mdeg;
  };
  for (const Case& c : {Case{"M 2 50", C::AXIS_Q2, 44'000 + 5'000}, Case{"M 4 -1", C::AXIS_Q2, -44'000 + 5'000},
                        Case{"M 8 1", C::AXIS_Q1, -44'000 - 10'000}, Case{"M 16 100", C::AXIS_Q1, 44'000 - 10'000}}) {
    const Plan p = plan(c.line);
    ASSERT_TRUE(p.command) << c.line;
    EXPECT_EQ(p.command->kind, int8_t{C::KIND_JOG}) << c.line;
    EXPECT_EQ(p.command->axis, c.axis) << c.line;
    EXPECT_EQ(p.command->delta_mdeg, c.delta_mdeg) << c.line;
  }
}

TEST_F(RotatorTest, ParkGoesToTheLastAcceptedAlignedPosition) {
  const Plan p = plan("K");
  ASSERT_TRUE(p.command);
  EXPECT_EQ(p.command->kind, int8_t{C::KIND_GOTO});
  EXPECT_EQ(p.command->q_mdeg[0], 1'250);
  EXPECT_EQ(p.command->q_mdeg[1], -750);
}

TEST_F(RotatorTest, DumpStateAdvertisesTheSoftLimitsAsRotctlReadsThem) {
  config.soft_limit_mdeg = 30'500;
  const Plan p = plan("\\dump_state");
  ASSERT_TRUE(p.reply);
  const RotRequest request = parse_request("\\dump_state").request;
  EXPECT_EQ(render_reply(request, *p.reply),
            "1\n2\nmin_az=-30.500000\nmax_az=30.500000\nmin_el=-30.500000\nmax_el=30.500000\nsouth_zero=0\n"
            "rot_type=AzEl\ndone\n");
}

TEST_F(RotatorTest, AckGivesTheReplyAndQuitCloses) {
  aamsg::command_ack_t ack{};
  ack.result = aamsg::command_ack_t::RESULT_ACCEPTED;
  EXPECT_EQ(reply_to_ack(ack).code, Rprt::ok);
  ack.result = aamsg::command_ack_t::RESULT_REJECTED;
  EXPECT_EQ(reply_to_ack(ack).code, Rprt::rejected);
  EXPECT_TRUE(plan("q").close);
}

}  // namespace
}  // namespace aa::gw
