// The parameter table: keys are unique and found by part and field, the
// defaults lie inside the ranges, and a configuration with a parameter out
// of its range is refused naming that parameter's key.
#include "aa/fw/params.hpp"
#include "aa/ground/reason_text.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "aa/fw/config.hpp"
#include "aa/fw/firmware.hpp"

namespace aa::fw {
namespace {

std::string key(const ParamInfo& p) { return std::string(reason_text(p.part)) + "." + reason_text(p.field); }

TEST(ParamTable, KeysAreUniqueAndFoundByPartAndField) {
  std::set<std::string> keys;
  for (std::size_t i = 0; i < kParamCount; ++i) {
    EXPECT_TRUE(keys.insert(key(kParams[i])).second) << key(kParams[i]);
    ParamId found{};
    ASSERT_TRUE(find_param(reason_text(kParams[i].part), reason_text(kParams[i].field), found));
    EXPECT_EQ(index(found), i);
    EXPECT_LE(kParams[i].min, kParams[i].max);
  }
  ParamId none{};
  EXPECT_FALSE(find_param("servo[0]", "kp", none));
  EXPECT_FALSE(find_param("servo", "kp_mv_per_deg", none));
  EXPECT_FALSE(find_param(nullptr, "hold_ms", none));
}

TEST(ParamTable, TheDefaultsAreInsideTheRanges) {
  const FirmwareConfig c = default_firmware_config();
  for (std::size_t i = 0; i < kParamCount; ++i) {
    const auto id = static_cast<ParamId>(i);
    EXPECT_EQ(param_range_refusal(id, param_value({c.servo[0].pid, c.servo[1].pid, c.rsl}, id)), AckReason::none) << key(kParams[i]);
  }
}

TEST(ParamTable, WithGainsRoundTripsThroughTheTablesUnits) {
  const PidConfig pid = with_gains(default_firmware_config().servo[0].pid, {12345, 2500, 75});
  const ParamSources from{pid, pid, default_firmware_config().rsl};
  EXPECT_EQ(param_value(from, ParamId::q1_kp), 12345);
  EXPECT_EQ(param_value(from, ParamId::q1_ti), 2500);
  EXPECT_EQ(param_value(from, ParamId::q1_td), 75);
  EXPECT_EQ(pid.derivative_filter_time_us, 75000 / 20);
}

// A configuration with one parameter beyond its range, per parameter and side.
TEST(ParamTable, AConfigurationOutOfAParametersRangeIsRefusedNamingItsKey) {
  for (std::size_t i = 0; i < kParamCount; ++i) {
    for (const bool above : {false, true}) {
      const auto id = static_cast<ParamId>(i);
      const bool kp = id == ParamId::q1_kp || id == ParamId::q2_kp;
      if (kp && above) continue;  // a Q16.16 gain holds no more than the range's top
      FirmwareConfig c = default_firmware_config();
      const int64_t bound = above ? int64_t{kParams[i].max} + 1 : int64_t{kParams[i].min} - 1;
      const auto beyond = static_cast<int32_t>(bound);
      const int axis = id == ParamId::q2_kp || id == ParamId::q2_ti || id == ParamId::q2_td ? 1 : 0;
      PidConfig& pid = c.servo[axis].pid;
      switch (id) {
        case ParamId::q1_kp:
        case ParamId::q2_kp: pid.gain = Q16_16::from_ratio(beyond, 1000); break;
        case ParamId::q1_ti:
        case ParamId::q2_ti: pid.integral_time_us = beyond * 1000; break;
        case ParamId::q1_td:
        case ParamId::q2_td: pid.derivative_time_us = beyond * 1000; break;
        case ParamId::expected_rsl: c.rsl.expected_rsl_cdbm = beyond; break;
        case ParamId::alarm_margin: c.rsl.alarm_margin_cdb = beyond; break;
        case ParamId::hysteresis: c.rsl.hysteresis_cdb = beyond; break;
        case ParamId::hold: c.rsl.hold_ms = static_cast<uint32_t>(beyond); break;
      }
      const ConfigError e = Firmware::check_config(c);
      ASSERT_FALSE(e.ok()) << key(kParams[i]) << (above ? " above" : " below");
      ASSERT_NE(e.part, ConfigPart::none);
      EXPECT_EQ(config_key(e), key(kParams[i])) << (above ? " above" : " below");
    }
  }
}

}  // namespace
}  // namespace aa::fw
