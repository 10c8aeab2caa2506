// Operator commands: LCM frames decoded and validated by the firmware, with
// the default limits (soft limit 44000 mdeg, kp <= 1e6 mV/deg, ti <= 60 s,
// td <= 10 s).
#include "aa/fw/commands.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "aa/fw/config.hpp"
#include "aa/fw/params.hpp"
#include "aa/ground/reason_text.hpp"
#include "aamsg_command_t.h"
#include "aamsg_command_ack_t.h"

namespace aa::fw {
namespace {

const CommandLimits kLimits = default_firmware_config().commands;

Q16_16 deg_of_mdeg(int32_t mdeg) { return Q16_16::from_ratio(mdeg, 1000); }

aamsg_command_t message(int8_t kind) {
  aamsg_command_t m{};
  m.utime = 123456789;
  m.seq = 42;
  m.kind = kind;
  return m;
}

std::vector<uint8_t> encode(const aamsg_command_t& m) {
  std::vector<uint8_t> bytes(static_cast<std::size_t>(aamsg_command_t_encoded_size(&m)));
  const int n = aamsg_command_t_encode(bytes.data(), 0, static_cast<int>(bytes.size()), &m);
  EXPECT_EQ(n, static_cast<int>(bytes.size()));
  return bytes;
}

DecodedCommand decode(const std::vector<uint8_t>& bytes) { return decode_command(bytes.data(), bytes.size(), kLimits); }
DecodedCommand decode(const aamsg_command_t& m) { return decode(encode(m)); }

void expect_rejected(const DecodedCommand& d, const char* reason, int32_t seq, int8_t kind) {
  EXPECT_FALSE(d.accepted);
  EXPECT_STREQ(reason_text(d.reason), reason);
  EXPECT_EQ(d.seq, seq);
  EXPECT_EQ(d.kind, kind);
}

void expect_accepted(const DecodedCommand& d, int32_t seq, int8_t kind) {
  EXPECT_TRUE(d.accepted) << reason_text(d.reason);
  EXPECT_STREQ(reason_text(d.reason), "");
  EXPECT_EQ(d.seq, seq);
  EXPECT_EQ(d.kind, kind);
  EXPECT_EQ(d.command.seq, seq);
  EXPECT_EQ(static_cast<int8_t>(d.command.kind), kind);
}

TEST(Commands, DefaultLimitsAreThePositionersOnes) {
  EXPECT_EQ(kLimits.soft_limit_mdeg, 44000);
  // The gains' ranges are the parameter table's.
  EXPECT_EQ(param_info(ParamId::q1_kp).max, 32768000);
  EXPECT_EQ(param_info(ParamId::q2_ti).max, 60000);
  EXPECT_EQ(param_info(ParamId::q1_td).max, 10000);
}

// ---- Each kind ---------------------------------------------------------------

TEST(Commands, StopDecodes) {
  aamsg_command_t m = message(AAMSG_COMMAND_T_KIND_STOP);
  m.axis = 7;  // ignored: stop needs no axis
  m.q_mdeg[0] = 999999;  // and no range
  const DecodedCommand d = decode(m);
  expect_accepted(d, 42, 0);
  EXPECT_EQ(d.command.kind, CommandKind::stop);
}

TEST(Commands, GotoDecodesTargetsFromMilliDegrees) {
  const int32_t cases[][2] = {{0, 0}, {12345, -6789}, {44000, -44000}, {-44000, 44000}, {1, -1}, {-43999, 7}};
  for (const auto& c : cases) {
    aamsg_command_t m = message(AAMSG_COMMAND_T_KIND_GOTO);
    m.seq = c[0] ^ c[1];
    m.q_mdeg[0] = c[0];
    m.q_mdeg[1] = c[1];
    const DecodedCommand d = decode(m);
    expect_accepted(d, m.seq, 1);
    EXPECT_EQ(d.command.kind, CommandKind::go_to);
    EXPECT_EQ(d.command.target_deg[0], deg_of_mdeg(c[0]));
    EXPECT_EQ(d.command.target_deg[1], deg_of_mdeg(c[1]));
    // Nearest Q16.16 to the milli-degrees: within half an LSB.
    EXPECT_NEAR(d.command.target_deg[0].raw(), c[0] * 65.536, 0.5);
    EXPECT_NEAR(d.command.target_deg[1].raw(), c[1] * 65.536, 0.5);
  }
  // The limit itself is exactly 44 deg.
  aamsg_command_t m = message(AAMSG_COMMAND_T_KIND_GOTO);
  m.q_mdeg[0] = 44000;
  m.q_mdeg[1] = -44000;
  const DecodedCommand d = decode(m);
  EXPECT_EQ(d.command.target_deg[0], Q16_16::from_int(44));
  EXPECT_EQ(d.command.target_deg[1], Q16_16::from_int(-44));
}

TEST(Commands, JogDecodesDeltaAndAxis) {
  for (int8_t axis : {int8_t{0}, int8_t{1}}) {
    for (int32_t delta : {0, 1, -1, 2500, -88000, 88000}) {
      aamsg_command_t m = message(AAMSG_COMMAND_T_KIND_JOG);
      m.axis = axis;
      m.delta_mdeg = delta;
      const DecodedCommand d = decode(m);
      expect_accepted(d, 42, 2);
      EXPECT_EQ(d.command.kind, CommandKind::jog);
      EXPECT_EQ(d.command.axis, axis == 0 ? hal::Axis::q1 : hal::Axis::q2);
      EXPECT_EQ(d.command.delta_deg, deg_of_mdeg(delta));
      EXPECT_NEAR(d.command.delta_deg.raw(), delta * 65.536, 0.5);
    }
  }
}

TEST(Commands, SetGainsDecodesTheFields) {
  aamsg_command_t m = message(AAMSG_COMMAND_T_KIND_SET_GAINS);
  m.axis = 1;
  m.kp_mv_per_deg = 30700;
  m.ti_ms = 3000;
  m.td_ms = 218;
  DecodedCommand d = decode(m);
  expect_accepted(d, 42, 3);
  EXPECT_EQ(d.command.kind, CommandKind::set_gains);
  EXPECT_EQ(d.command.axis, hal::Axis::q2);
  EXPECT_EQ(d.command.gains.kp_mv_per_deg, 30700);
  EXPECT_EQ(d.command.gains.ti_ms, 3000);
  EXPECT_EQ(d.command.gains.td_ms, 218);
  // The extremes of each range.
  m.axis = 0;
  m.kp_mv_per_deg = 1;
  m.ti_ms = 0;
  m.td_ms = 0;
  d = decode(m);
  expect_accepted(d, 42, 3);
  EXPECT_EQ(d.command.axis, hal::Axis::q1);
  EXPECT_EQ(d.command.gains.kp_mv_per_deg, 1);
  m.kp_mv_per_deg = 1000000;
  m.ti_ms = 60000;
  m.td_ms = 10000;
  d = decode(m);
  expect_accepted(d, 42, 3);
  EXPECT_EQ(d.command.gains.kp_mv_per_deg, 1000000);
  EXPECT_EQ(d.command.gains.ti_ms, 60000);
  EXPECT_EQ(d.command.gains.td_ms, 10000);
}

TEST(Commands, SeqIsEchoedWhateverItsValue) {
  for (int32_t seq : {0, -1, 1, std::numeric_limits<int32_t>::max(), std::numeric_limits<int32_t>::min()}) {
    aamsg_command_t m = message(AAMSG_COMMAND_T_KIND_STOP);
    m.seq = seq;
    expect_accepted(decode(m), seq, 0);
  }
}

// ---- Rejections with their reasons -------------------------------------------

TEST(Commands, UnknownKindIsRejectedAndEchoed) {
  for (int kind : {13, 14, 127, -1, -128}) {
    aamsg_command_t m = message(static_cast<int8_t>(kind));
    m.seq = 7;
    expect_rejected(decode(m), "unknown command kind", 7, static_cast<int8_t>(kind));
  }
}

TEST(Commands, CommissionCarriesItsBearingAndRadius) {
  aamsg_command_t m = message(AAMSG_COMMAND_T_KIND_COMMISSION);
  m.q_mdeg[0] = 12000;
  m.q_mdeg[1] = -44000;
  m.radius_mdeg = 20000;
  const DecodedCommand d = decode(m);
  expect_accepted(d, 42, AAMSG_COMMAND_T_KIND_COMMISSION);
  EXPECT_EQ(d.command.bearing_mdeg[0], 12000);
  EXPECT_EQ(d.command.bearing_mdeg[1], -44000);
  EXPECT_EQ(d.command.radius_mdeg, 20000);
}

TEST(Commands, CommissionBeyondTheSoftLimitOrWithoutARadiusIsRejected) {
  aamsg_command_t m = message(AAMSG_COMMAND_T_KIND_COMMISSION);
  m.radius_mdeg = 10000;
  m.q_mdeg[0] = 44001;
  expect_rejected(decode(m), "q1 bearing beyond the soft limit", 42, AAMSG_COMMAND_T_KIND_COMMISSION);
  m.q_mdeg[0] = 0;
  m.q_mdeg[1] = std::numeric_limits<int32_t>::min();
  expect_rejected(decode(m), "q2 bearing beyond the soft limit", 42, AAMSG_COMMAND_T_KIND_COMMISSION);
  m.q_mdeg[1] = 0;
  for (int32_t radius : {0, -1, std::numeric_limits<int32_t>::min()}) {
    m.radius_mdeg = radius;
    expect_rejected(decode(m), "search radius must be positive", 42, AAMSG_COMMAND_T_KIND_COMMISSION);
  }
}

TEST(Commands, BadAxisIsRejectedForJogAndSetGains) {
  for (int8_t kind : {int8_t{AAMSG_COMMAND_T_KIND_JOG}, int8_t{AAMSG_COMMAND_T_KIND_SET_GAINS}}) {
    for (int axis : {2, 3, -1, 127, -128}) {
      aamsg_command_t m = message(kind);
      m.axis = static_cast<int8_t>(axis);
      m.delta_mdeg = 1000;
      m.kp_mv_per_deg = 1000;
      expect_rejected(decode(m), "axis must be 0 (q1) or 1 (q2)", 42, kind);
    }
  }
  // Goto ignores the axis field (it has both targets).
  aamsg_command_t m = message(AAMSG_COMMAND_T_KIND_GOTO);
  m.axis = 9;
  expect_accepted(decode(m), 42, 1);
}

TEST(Commands, GotoBeyondTheSoftLimitIsRejectedPerAxis) {
  const int32_t bad[] = {44001, -44001, 100000, std::numeric_limits<int32_t>::max(), std::numeric_limits<int32_t>::min()};
  for (int32_t q : bad) {
    aamsg_command_t m = message(AAMSG_COMMAND_T_KIND_GOTO);
    m.q_mdeg[0] = q;
    m.q_mdeg[1] = 0;
    expect_rejected(decode(m), "q1 target beyond the soft limit", 42, 1);
    m.q_mdeg[0] = 0;
    m.q_mdeg[1] = q;
    expect_rejected(decode(m), "q2 target beyond the soft limit", 42, 1);
    m.q_mdeg[0] = q;  // both bad: the first is reported
    expect_rejected(decode(m), "q1 target beyond the soft limit", 42, 1);
  }
}

TEST(Commands, JogLargerThanTheTravelIsRejected) {
  for (int32_t delta : {88001, -88001, std::numeric_limits<int32_t>::max(), std::numeric_limits<int32_t>::min()}) {
    aamsg_command_t m = message(AAMSG_COMMAND_T_KIND_JOG);
    m.axis = 1;
    m.delta_mdeg = delta;
    expect_rejected(decode(m), "jog larger than the travel", 42, 2);
  }
}

TEST(Commands, GainsOutOfRangeAreRejectedWithTheirReason) {
  const auto gains = [](int32_t kp, int32_t ti, int32_t td) {
    aamsg_command_t m = message(AAMSG_COMMAND_T_KIND_SET_GAINS);
    m.axis = 0;
    m.kp_mv_per_deg = kp;
    m.ti_ms = ti;
    m.td_ms = td;
    return decode(m);
  };
  constexpr int32_t kMin = std::numeric_limits<int32_t>::min();
  constexpr int32_t kMax = std::numeric_limits<int32_t>::max();
  for (int32_t kp : {0, -1, 32768001, kMin, kMax}) expect_rejected(gains(kp, 100, 100), "kp out of range", 42, 3);
  for (int32_t ti : {-1, 60001, kMin, kMax}) expect_rejected(gains(1000, ti, 100), "ti out of range", 42, 3);
  for (int32_t td : {-1, 10001, kMin, kMax}) expect_rejected(gains(1000, 100, td), "td out of range", 42, 3);
  // Checked in the order kp, ti, td.
  expect_rejected(gains(0, -1, -1), "kp out of range", 42, 3);
  expect_rejected(gains(1, -1, -1), "ti out of range", 42, 3);
}

// ---- Malformed frames ----------------------------------------------------------

constexpr const char* kNotACommand = "frame is not an aamsg.command_t";

TEST(Commands, EmptyFrameIsRejected) {
  const uint8_t byte = 0;
  expect_rejected(decode_command(&byte, 0, kLimits), kNotACommand, -1, -1);
  expect_rejected(decode_command(nullptr, 0, kLimits), kNotACommand, -1, -1);
}

TEST(Commands, EveryTruncationOfAValidFrameIsRejected) {
  aamsg_command_t m = message(AAMSG_COMMAND_T_KIND_GOTO);
  m.q_mdeg[0] = 1000;
  const std::vector<uint8_t> bytes = encode(m);
  ASSERT_EQ(bytes.size(), 72u);  // 8 fingerprint + 8 + 4 + 1 + 1 + 2 x 4 + 8 x 4 + 2 + 4 + 4
  expect_accepted(decode(bytes), 42, 1);
  for (std::size_t len = 0; len < bytes.size(); ++len) {
    // A copy of exactly len bytes, so that reading past it would be caught by ASan.
    const std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(len));
    SCOPED_TRACE(len);
    expect_rejected(decode_command(cut.data(), cut.size(), kLimits), kNotACommand, -1, -1);
  }
}

TEST(Commands, TrailingBytesAfterAValidFrameAreIgnored) {
  aamsg_command_t m = message(AAMSG_COMMAND_T_KIND_STOP);
  std::vector<uint8_t> bytes = encode(m);
  bytes.insert(bytes.end(), {0xde, 0xad, 0xbe, 0xef});
  expect_accepted(decode(bytes), 42, 0);
}

TEST(Commands, WrongFingerprintIsRejected) {
  // Another LCM type of the project (the acknowledgement) is not a command.
  aamsg_command_ack_t ack{};
  char reason[] = "ok";
  ack.utime = 1;
  ack.seq = 42;
  ack.kind = 1;
  ack.result = 0;
  ack.reason = reason;
  std::vector<uint8_t> ack_bytes(static_cast<std::size_t>(aamsg_command_ack_t_encoded_size(&ack)) + 64, 0);
  ASSERT_GT(aamsg_command_ack_t_encode(ack_bytes.data(), 0, static_cast<int>(ack_bytes.size()), &ack), 0);
  expect_rejected(decode(ack_bytes), kNotACommand, -1, -1);

  // One flipped bit anywhere in the fingerprint.
  aamsg_command_t m = message(AAMSG_COMMAND_T_KIND_STOP);
  const std::vector<uint8_t> good = encode(m);
  for (int bit = 0; bit < 64; ++bit) {
    std::vector<uint8_t> bad = good;
    bad[static_cast<std::size_t>(bit / 8)] ^= static_cast<uint8_t>(1u << (bit % 8));
    SCOPED_TRACE(bit);
    expect_rejected(decode(bad), kNotACommand, -1, -1);
  }
}

TEST(Commands, LengthAbove2GiBIsRejectedWithoutReading) {
  aamsg_command_t m = message(AAMSG_COMMAND_T_KIND_STOP);
  const std::vector<uint8_t> good = encode(m);
  // The length does not fit the decoder's int: rejected before any byte is read
  // past the buffer (only the size is wrong here, the bytes are a valid frame).
  if constexpr (sizeof(std::size_t) > 4) {
    expect_rejected(decode_command(good.data(), std::size_t{0x80000000}, kLimits), kNotACommand, -1, -1);
    expect_rejected(decode_command(good.data(), std::numeric_limits<std::size_t>::max(), kLimits), kNotACommand, -1,
                    -1);
  }
}

bool in_range(const DecodedCommand& d) {
  const Command& c = d.command;
  const Q16_16 limit = deg_of_mdeg(kLimits.soft_limit_mdeg);
  switch (c.kind) {
    case CommandKind::stop:
      return true;
    case CommandKind::go_to:
      return c.target_deg[0] <= limit && c.target_deg[0] >= -limit && c.target_deg[1] <= limit &&
             c.target_deg[1] >= -limit;
    case CommandKind::jog:
      return (c.axis == hal::Axis::q1 || c.axis == hal::Axis::q2) && c.delta_deg <= limit + limit &&
             c.delta_deg >= -(limit + limit);
    case CommandKind::set_gains:
      return (c.axis == hal::Axis::q1 || c.axis == hal::Axis::q2) && c.gains.kp_mv_per_deg >= 1 &&
             c.gains.kp_mv_per_deg <= 32768000 && c.gains.ti_ms >= 0 && c.gains.ti_ms <= 60000 &&
             c.gains.td_ms >= 0 && c.gains.td_ms <= 10000;
    case CommandKind::get_param:
      return c.param_id >= 0 && c.param_id < static_cast<int16_t>(kParamCount);
    case CommandKind::set_param:
      return c.param_id >= 0 && c.param_id < static_cast<int16_t>(kParamCount) &&
             param_range_refusal(static_cast<ParamId>(c.param_id), c.param_value) == AckReason::none;
    case CommandKind::start_align:
    case CommandKind::abort:
    case CommandKind::hold:
    case CommandKind::clear_fault:
      return true;
    case CommandKind::commission:
      return c.radius_mdeg > 0 && c.bearing_mdeg[0] <= kLimits.soft_limit_mdeg && c.bearing_mdeg[0] >= -kLimits.soft_limit_mdeg &&
             c.bearing_mdeg[1] <= kLimits.soft_limit_mdeg && c.bearing_mdeg[1] >= -kLimits.soft_limit_mdeg;
    case CommandKind::set_expected_rsl:
      return c.expected_rsl_cdbm >= -20000 && c.expected_rsl_cdbm <= 5000;
    case CommandKind::set_thresholds:
      return c.alarm_margin_cdb >= 1 && c.alarm_margin_cdb <= 10000 && c.hysteresis_cdb >= 0 &&
             c.hysteresis_cdb <= c.alarm_margin_cdb && c.hold_ms >= 0 && c.hold_ms <= 600000;
  }
  return false;
}

// 100,000 seeded random frames of 0..300 bytes; a quarter of them start with
// the right fingerprint so that the field checks are reached too.
TEST(Commands, RandomFramesNeverCrashAndEveryResultIsConsistent) {
  std::mt19937_64 rng(20240611);
  const std::vector<uint8_t> valid = encode(message(AAMSG_COMMAND_T_KIND_STOP));
  std::uniform_int_distribution<int> length(0, 300);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> flavour(0, 3);
  int accepted = 0;
  int decoded = 0;
  int not_decoded = 0;
  for (int n = 0; n < 100000; ++n) {
    const auto len = static_cast<std::size_t>(length(rng));
    std::vector<uint8_t> frame(len);
    for (auto& b : frame) b = static_cast<uint8_t>(byte(rng));
    const int f = flavour(rng);
    if (f >= 1 && len > 0) std::memcpy(frame.data(), valid.data(), std::min<std::size_t>(8, len));  // fingerprint
    // Layout: fingerprint 0..7, utime 8..15, seq 16..19, kind 20, axis 21,
    // then six big-endian int32 from 22: q_mdeg[2], delta, kp, ti, td.
    if (f >= 2 && len > 21) {
      frame[20] = static_cast<uint8_t>(byte(rng) % 5);  // kind: mostly valid
      frame[21] = static_cast<uint8_t>(byte(rng) % 3);  // axis: mostly valid
    }
    if (f == 3 && len >= 46) {
      // Small field values, so that some are in range: clear (or set, for a
      // small negative value) the high bytes.
      for (std::size_t at = 22; at + 4 <= 46; at += 4) {
        frame[at] = 0;
        frame[at + 1] = static_cast<uint8_t>(frame[at + 1] & 0x01);
        if (byte(rng) & 1) {  // negative small
          frame[at] = 0xff;
          frame[at + 1] = 0xff;
        }
      }
    }
    const DecodedCommand d = decode_command(frame.data(), frame.size(), kLimits);
    ASSERT_EQ(d.accepted, d.reason == AckReason::none) << n;
    if (d.accepted) {
      ++accepted;
      ASSERT_STREQ(reason_text(d.reason), "") << n;
      ASSERT_TRUE(in_range(d)) << n;
      ASSERT_EQ(d.seq, d.command.seq);
      ASSERT_EQ(d.kind, static_cast<int8_t>(d.command.kind));
    } else {
      ASSERT_GT(std::strlen(reason_text(d.reason)), 0u) << n;
    }
    if (d.seq == -1 && d.kind == -1 && std::strcmp(reason_text(d.reason), kNotACommand) == 0) {
      ++not_decoded;
      ASSERT_FALSE(d.accepted);
      ASSERT_TRUE(len < 72 || std::memcmp(frame.data(), valid.data(), 8) != 0) << n;
    } else {
      ++decoded;
      ASSERT_GE(len, 72u) << n;  // decoded only a whole frame
      ASSERT_EQ(std::memcmp(frame.data(), valid.data(), 8), 0) << n;
    }
  }
  // The generator reaches every outcome.
  EXPECT_GT(accepted, 1000);
  EXPECT_GT(decoded, 10000);
  EXPECT_GT(not_decoded, 10000);
  std::cout << "random frames: " << accepted << " accepted, " << decoded << " decoded, " << not_decoded
            << " not a command_t\n";
}

// ---- jog_target_ok ---------------------------------------------------------------

TEST(Commands, JogTargetOkAtTheSoftLimit) {
  const Q16_16 limit = Q16_16::from_int(44);
  EXPECT_TRUE(jog_target_ok(Q16_16{}, limit, kLimits));
  EXPECT_TRUE(jog_target_ok(Q16_16{}, -limit, kLimits));
  EXPECT_TRUE(jog_target_ok(limit, Q16_16{}, kLimits));
  EXPECT_TRUE(jog_target_ok(-limit, Q16_16{}, kLimits));
  EXPECT_TRUE(jog_target_ok(Q16_16::from_int(40), Q16_16::from_int(4), kLimits));
  EXPECT_TRUE(jog_target_ok(Q16_16::from_int(-40), Q16_16::from_int(-4), kLimits));
  EXPECT_TRUE(jog_target_ok(limit, -(limit + limit), kLimits));  // from one limit to the other
  EXPECT_TRUE(jog_target_ok(-limit, limit + limit, kLimits));
  // Well beyond (a millidegree and more).
  EXPECT_FALSE(jog_target_ok(Q16_16{}, deg_of_mdeg(44001), kLimits));
  EXPECT_FALSE(jog_target_ok(Q16_16{}, deg_of_mdeg(-44001), kLimits));
  EXPECT_FALSE(jog_target_ok(Q16_16::from_int(40), Q16_16::from_int(5), kLimits));
  EXPECT_FALSE(jog_target_ok(Q16_16::from_int(-40), Q16_16::from_int(-5), kLimits));
  EXPECT_FALSE(jog_target_ok(limit, deg_of_mdeg(2), kLimits));
}

TEST(Commands, JogTargetOkWithExtremeValuesDoesNotOverflow) {
  const Q16_16 max = Q16_16::max();
  const Q16_16 min = Q16_16::min();
  EXPECT_FALSE(jog_target_ok(max, max, kLimits));
  EXPECT_FALSE(jog_target_ok(min, min, kLimits));
  EXPECT_FALSE(jog_target_ok(max, Q16_16{}, kLimits));
  EXPECT_FALSE(jog_target_ok(min, Q16_16{}, kLimits));
  EXPECT_FALSE(jog_target_ok(Q16_16{}, max, kLimits));
  EXPECT_FALSE(jog_target_ok(Q16_16{}, min, kLimits));
  // Opposite extremes cancel: the sum is -2^-16 deg, inside.
  EXPECT_TRUE(jog_target_ok(max, min, kLimits));
  EXPECT_TRUE(jog_target_ok(min, max, kLimits));
  // A saturated current target brought back in by a jog (in 64 bits, not wrapped).
  EXPECT_TRUE(jog_target_ok(max, -(max - Q16_16::from_int(10)), kLimits));
  // Extreme limits.
  const CommandLimits wide{std::numeric_limits<int32_t>::max()};
  EXPECT_TRUE(jog_target_ok(max, max, wide));
  EXPECT_TRUE(jog_target_ok(min, min, wide));
  const CommandLimits zero{0};
  EXPECT_TRUE(jog_target_ok(Q16_16{}, Q16_16{}, zero));
  EXPECT_FALSE(jog_target_ok(Q16_16{}, deg_of_mdeg(1), zero));
}

// Regression: jog_target_ok converted the target to milli-degrees with a
// truncating division, so targets up to 65 Q16.16 LSB (just under 1 mdeg)
// beyond +-44 deg passed, which AxisServo::move_to (exact 44 deg limit) then
// rejected after the jog had been acknowledged as accepted. Reachable e.g.
// from a stop() target of 44 deg - 10 LSB plus a jog of +1 mdeg (66 LSB).
TEST(Commands, JogTargetOkRejectsTargetsJustBeyondTheSoftLimit) {
  const Q16_16 limit = Q16_16::from_int(44);
  const Q16_16 lsb = Q16_16::from_raw(1);
  EXPECT_FALSE(jog_target_ok(limit, lsb, kLimits)) << "44 deg + 2^-16 deg is beyond the 44000 mdeg limit";
  EXPECT_FALSE(jog_target_ok(-limit, -lsb, kLimits)) << "-44 deg - 2^-16 deg is beyond the limit";
  EXPECT_FALSE(jog_target_ok(limit - Q16_16::from_raw(10), deg_of_mdeg(1), kLimits))
      << "44 deg + 56 LSB (0.85 mdeg) beyond the limit";
  EXPECT_FALSE(jog_target_ok(limit, Q16_16::from_raw(65), kLimits));
  // And what the servo accepts, jog_target_ok accepts: exactly +-44 deg.
  EXPECT_TRUE(jog_target_ok(limit - lsb, lsb, kLimits));
  EXPECT_TRUE(jog_target_ok(-limit + lsb, -lsb, kLimits));
  EXPECT_TRUE(jog_target_ok(limit - Q16_16::from_raw(66), deg_of_mdeg(1), kLimits));
}

}  // namespace
}  // namespace aa::fw
