// GET_PARAM and SET_PARAM as the operator sees them (the firmware on a
// FakeBoard, command_t bytes in, command_ack_t and servo_status_t out), the
// older SET_* commands' values in the store, and what a restart (a new
// firmware on the same board: NV kept) puts in force.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "aa/fw/config.hpp"
#include "aa/ground/reason_text.hpp"
#include "aa/fw/firmware.hpp"
#include "aa/fw/params.hpp"
#include "aa/hal_testing/fakes.hpp"
#include "aamsg_command_ack_t.h"
#include "aamsg_command_t.h"
#include "aamsg_servo_status_t.h"

namespace aa::hal_testing {
namespace {

using fw::ParamId;

struct Ack {
  int8_t result = -1;
  std::string reason;
  int16_t param_id = -2;
  int32_t param_value = 0;
};

class Params : public ::testing::Test {
 protected:
  void SetUp() override { boot(); }

  // A cold start on the same board: NV storage kept.
  void boot() {
    firmware.reset();
    firmware.emplace(fake.board);
    ASSERT_TRUE(firmware->init(fw::default_firmware_config()).ok());
  }

  // Sends c and runs one command cycle (10 ticks); the ack it got.
  Ack send(aamsg_command_t c) {
    c.seq = ++seq_;
    std::array<uint8_t, hal::kMaxFrameBytes> buf{};
    const int len = aamsg_command_t_encode(buf.data(), 0, static_cast<int>(buf.size()), &c);
    fake.commands.queued.emplace_back(buf.begin(), buf.begin() + len);
    fake.telemetry.frames.clear();
    run(10);
    for (const auto& f : fake.telemetry.frames) {
      if (f.value.channel != static_cast<uint8_t>(hal::Channel::command_ack)) continue;
      aamsg_command_ack_t a{};
      const auto& bytes = f.value.bytes;
      EXPECT_GT(aamsg_command_ack_t_decode(bytes.data(), 0, static_cast<int>(bytes.size()), &a), 0);
      Ack out{a.result, a.reason, a.param_id, a.param_value};
      aamsg_command_ack_t_decode_cleanup(&a);
      return out;
    }
    ADD_FAILURE() << "no ack";
    return {};
  }
  void run(int ticks) {
    for (int i = 0; i < ticks; ++i) {
      firmware->tick();
      fake.clock.advance();
    }
  }
  Ack get(ParamId id) {
    aamsg_command_t c{};
    c.kind = AAMSG_COMMAND_T_KIND_GET_PARAM;
    c.param_id = static_cast<int16_t>(id);
    return send(c);
  }
  Ack set(ParamId id, int32_t value) {
    aamsg_command_t c{};
    c.kind = AAMSG_COMMAND_T_KIND_SET_PARAM;
    c.param_id = static_cast<int16_t>(id);
    c.param_value = value;
    return send(c);
  }
  // servo_status_t.param_store of the next status record.
  int8_t param_store() {
    fake.telemetry.frames.clear();
    run(50);
    for (const auto& f : fake.telemetry.frames) {
      if (f.value.channel != static_cast<uint8_t>(hal::Channel::servo_status)) continue;
      aamsg_servo_status_t s{};
      const auto& bytes = f.value.bytes;
      EXPECT_GT(aamsg_servo_status_t_decode(bytes.data(), 0, static_cast<int>(bytes.size()), &s), 0);
      return s.param_store;
    }
    ADD_FAILURE() << "no servo_status_t";
    return -1;
  }

  FakeBoard fake;
  std::optional<fw::Firmware> firmware;
  int32_t seq_ = 0;
};

// The configuration's values, in each parameter's unit.
int32_t default_of(ParamId id) {
  const fw::FirmwareConfig c = fw::default_firmware_config();
  return fw::param_value({c.servo[0].pid, c.servo[1].pid, c.rsl}, id);
}

TEST_F(Params, GetOfEachKeyAnswersItsValueInForce) {
  for (std::size_t i = 0; i < fw::kParamCount; ++i) {
    const auto id = static_cast<ParamId>(i);
    const Ack ack = get(id);
    EXPECT_EQ(ack.result, AAMSG_COMMAND_ACK_T_RESULT_ACCEPTED) << i;
    EXPECT_EQ(ack.param_id, static_cast<int16_t>(i));
    EXPECT_EQ(ack.param_value, default_of(id)) << fw::param_key(static_cast<fw::ParamId>(i));
  }
  // the defaults of the paper's positioner, as docs/parameters.md lists them
  EXPECT_EQ(get(ParamId::alarm_margin).param_value, 80);
  EXPECT_EQ(get(ParamId::q1_ti).param_value, 1000);
  EXPECT_EQ(param_store(), AAMSG_SERVO_STATUS_T_PARAMS_BLANK);
}

TEST_F(Params, SetOfEachKeyIsInForceAndGetAnswersIt) {
  // A value inside each range the parts accept too.
  const std::pair<ParamId, int32_t> wanted[] = {
      {ParamId::q1_kp, 20000}, {ParamId::q1_ti, 2000}, {ParamId::q1_td, 100},     {ParamId::q2_kp, 30000},
      {ParamId::q2_ti, 1500},  {ParamId::q2_td, 50},   {ParamId::expected_rsl, -4500}, {ParamId::alarm_margin, 200},
      {ParamId::hysteresis, 60}, {ParamId::hold, 3000}};
  static_assert(std::size(wanted) == fw::kParamCount);
  for (const auto& [id, value] : wanted) {
    const Ack ack = set(id, value);
    EXPECT_EQ(ack.result, AAMSG_COMMAND_ACK_T_RESULT_ACCEPTED) << ack.reason;
    EXPECT_EQ(ack.param_value, value);
    EXPECT_EQ(get(id).param_value, value);
  }
  EXPECT_EQ(fw::to_milli(firmware->servo(hal::Axis::q1).config().pid.gain), 20000);
  EXPECT_EQ(firmware->rsl().config().hold_ms, 3000u);
  EXPECT_EQ(param_store(), AAMSG_SERVO_STATUS_T_PARAMS_LOADED);
}

TEST_F(Params, ASetOutsideTheRangeIsRefusedWithItsReasonAndTheValueStays) {
  const int32_t kp = get(ParamId::q2_kp).param_value;
  const Ack high = set(ParamId::q2_kp, 32'768'001);
  EXPECT_EQ(high.result, AAMSG_COMMAND_ACK_T_RESULT_REJECTED);
  EXPECT_EQ(high.reason, "value above the parameter's maximum");
  EXPECT_EQ(high.param_id, static_cast<int16_t>(ParamId::q2_kp));
  EXPECT_EQ(high.param_value, kp);
  const Ack low = set(ParamId::alarm_margin, 0);
  EXPECT_EQ(low.reason, "value below the parameter's minimum");
  EXPECT_EQ(low.param_value, 80);
  // in range, but refused by the part: a hysteresis above the margin
  const Ack part = set(ParamId::hysteresis, 81);
  EXPECT_EQ(part.result, AAMSG_COMMAND_ACK_T_RESULT_REJECTED);
  EXPECT_EQ(part.reason, "thresholds rejected by the monitor");
  EXPECT_EQ(part.param_value, 30);
  const Ack unknown = set(static_cast<ParamId>(fw::kParamCount), 1);
  EXPECT_EQ(unknown.reason, "unknown parameter id");
  EXPECT_EQ(unknown.param_id, -1);
  EXPECT_EQ(get(ParamId::q2_kp).param_value, kp);
  EXPECT_TRUE(fake.nv.writes.empty());  // nothing refused was stored
}

TEST_F(Params, GainsThresholdsAndExpectedRslSetByCommandAreInForceAfterARestart) {
  aamsg_command_t gains{};
  gains.kind = AAMSG_COMMAND_T_KIND_SET_GAINS;
  gains.axis = AAMSG_COMMAND_T_AXIS_Q1;
  gains.kp_mv_per_deg = 25000;
  gains.ti_ms = 3000;
  gains.td_ms = 200;
  ASSERT_EQ(send(gains).result, AAMSG_COMMAND_ACK_T_RESULT_ACCEPTED);
  aamsg_command_t thresholds{};
  thresholds.kind = AAMSG_COMMAND_T_KIND_SET_THRESHOLDS;
  thresholds.alarm_margin_cdb = 150;
  thresholds.hysteresis_cdb = 40;
  thresholds.hold_ms = 5000;
  ASSERT_EQ(send(thresholds).result, AAMSG_COMMAND_ACK_T_RESULT_ACCEPTED);
  aamsg_command_t expected{};
  expected.kind = AAMSG_COMMAND_T_KIND_SET_EXPECTED_RSL;
  expected.expected_rsl_cdbm = -5200;
  ASSERT_EQ(send(expected).result, AAMSG_COMMAND_ACK_T_RESULT_ACCEPTED);
  ASSERT_EQ(set(ParamId::q2_ti, 2500).result, AAMSG_COMMAND_ACK_T_RESULT_ACCEPTED);

  boot();
  EXPECT_EQ(get(ParamId::q1_kp).param_value, 25000);
  EXPECT_EQ(get(ParamId::q1_ti).param_value, 3000);
  EXPECT_EQ(get(ParamId::q1_td).param_value, 200);
  EXPECT_EQ(firmware->servo(hal::Axis::q1).config().pid.derivative_filter_time_us, 10000);  // Td / 20
  EXPECT_EQ(get(ParamId::alarm_margin).param_value, 150);
  EXPECT_EQ(get(ParamId::hysteresis).param_value, 40);
  EXPECT_EQ(get(ParamId::hold).param_value, 5000);
  EXPECT_EQ(get(ParamId::expected_rsl).param_value, -5200);
  EXPECT_TRUE(firmware->alignment().status().reference_measured);  // as after the command itself
  EXPECT_EQ(get(ParamId::q2_ti).param_value, 2500);
  EXPECT_EQ(get(ParamId::q2_kp).param_value, default_of(ParamId::q2_kp));  // never set: the configuration's
  EXPECT_EQ(param_store(), AAMSG_SERVO_STATUS_T_PARAMS_LOADED);
}

TEST_F(Params, ACorruptStoreBootsWithTheDefaultsAndSaysSo) {
  ASSERT_EQ(set(ParamId::q1_kp, 25000).result, AAMSG_COMMAND_ACK_T_RESULT_ACCEPTED);
  const fw::FirmwareConfig config = fw::default_firmware_config();
  for (std::size_t i = 0; i < 2 * fw::ParamStore::kSlotBytes; ++i) fake.nv.bytes[config.nv_params_offset + i] ^= 0x5A;
  boot();
  EXPECT_EQ(get(ParamId::q1_kp).param_value, default_of(ParamId::q1_kp));
  EXPECT_EQ(param_store(), AAMSG_SERVO_STATUS_T_PARAMS_CORRUPT);
}

TEST_F(Params, AStoreOfAnotherVersionBootsWithTheDefaultsAndSaysSo) {
  ASSERT_EQ(set(ParamId::q1_kp, 25000).result, AAMSG_COMMAND_ACK_T_RESULT_ACCEPTED);
  const fw::FirmwareConfig config = fw::default_firmware_config();
  fake.nv.bytes[config.nv_params_offset + 2] = fw::ParamStore::kVersion + 1;  // the slot's version byte
  boot();
  EXPECT_EQ(get(ParamId::q1_kp).param_value, default_of(ParamId::q1_kp));
  EXPECT_EQ(param_store(), AAMSG_SERVO_STATUS_T_PARAMS_OTHER_VERSION);
}

TEST_F(Params, ATornWriteOfASetLeavesTheValueBeforeItAfterTheRestart) {
  ASSERT_EQ(set(ParamId::hold, 4000).result, AAMSG_COMMAND_ACK_T_RESULT_ACCEPTED);
  fake.nv.tear_after = 10;  // the power fails during the next write
  ASSERT_EQ(set(ParamId::hold, 9000).result, AAMSG_COMMAND_ACK_T_RESULT_ACCEPTED);
  fake.nv.tear_after = SIZE_MAX;
  boot();
  EXPECT_EQ(get(ParamId::hold).param_value, 4000);
  EXPECT_EQ(param_store(), AAMSG_SERVO_STATUS_T_PARAMS_LOADED);
}

TEST_F(Params, AFailedWriteLeavesTheValueInForceAndSaysSo) {
  fake.nv.fail = true;
  const Ack ack = set(ParamId::hold, 4000);
  EXPECT_EQ(ack.result, AAMSG_COMMAND_ACK_T_RESULT_ACCEPTED);
  EXPECT_EQ(ack.param_value, 4000);
  EXPECT_EQ(param_store(), AAMSG_SERVO_STATUS_T_PARAMS_WRITE_FAILED);
}

TEST_F(Params, AStoredValueOutsideItsRangeIsNotPutInForceAndSaysSo) {
  // A store another build wrote with the same layout: q1's kp 0 (below its
  // range) and a good hold time. The hold time is in force, the kp is not.
  fw::ParamStore store(fake.nv);
  store.set_offset(fw::default_firmware_config().nv_params_offset);
  fw::StoredParams stored{};
  stored.set = fw::param_bit(ParamId::q1_kp) | fw::param_bit(ParamId::hold);
  stored.value[fw::index(ParamId::q1_kp)] = 0;
  stored.value[fw::index(ParamId::hold)] = 4000;
  ASSERT_EQ(store.save(stored), hal::Status::ok);
  boot();
  EXPECT_EQ(get(ParamId::q1_kp).param_value, default_of(ParamId::q1_kp));
  EXPECT_EQ(get(ParamId::hold).param_value, 4000);
  EXPECT_EQ(param_store(), AAMSG_SERVO_STATUS_T_PARAMS_REFUSED);
}

TEST(ParamStorePlace, AStoreOverlappingThePositionOrBeyondTheStorageIsRefused) {
  for (const uint32_t offset : {0u, 31u, 200u}) {  // over the position's 32 bytes; 200 + 108 > 256
    FakeBoard fake;
    fw::Firmware firmware{fake.board};
    fw::FirmwareConfig config = fw::default_firmware_config();
    config.nv_params_offset = offset;
    const fw::ConfigError e = firmware.init(config);
    ASSERT_FALSE(e.ok()) << offset;
    EXPECT_STREQ(fw::reason_text(e.part), "firmware");
    EXPECT_STREQ(fw::reason_text(e.field), "nv_params_offset");
  }
  FakeBoard fake;
  fw::Firmware firmware{fake.board};
  fw::FirmwareConfig config = fw::default_firmware_config();
  config.nv_params_offset = 32;  // right after the position's slots, 148 bytes in all
  EXPECT_TRUE(firmware.init(config).ok());
}

}  // namespace
}  // namespace aa::hal_testing
