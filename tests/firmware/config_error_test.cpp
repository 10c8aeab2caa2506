// Each module's configure() says which field it refuses and why (ConfigError),
// and Firmware::init says which part of the configuration it came from.
#include <gtest/gtest.h>

#include <string>

#include "aa/fw/alignment.hpp"
#include "aa/ground/reason_text.hpp"
#include "aa/fw/config.hpp"
#include "aa/fw/firmware.hpp"

namespace {

using aa::fw::AlignmentSupervisor;
using aa::fw::ConfigError;
using aa::fw::Firmware;
using aa::fw::FirmwareConfig;

TEST(ConfigError, TheAngleHistoryHoldsTheSlowestReadingServed) {
  AlignmentSupervisor::Config c;  // 100 Hz
  // 1 Hz readings with a 2 s AGC: 2 s + 0.5 s.
  c.rsl_lag_ms = 2500;
  EXPECT_TRUE(AlignmentSupervisor::check_config(c).ok());
  c.rsl_lag_ms = 2550;  // 255 ticks: the oldest entry of 256
  EXPECT_TRUE(AlignmentSupervisor::check_config(c).ok());
  c.rsl_lag_ms = 2551;
  const ConfigError e = AlignmentSupervisor::check_config(c);
  ASSERT_FALSE(e.ok());
  EXPECT_STREQ(aa::fw::reason_text(e.field), "rsl_lag_ms");
  EXPECT_EQ(e.value, 2551);
  EXPECT_EQ(e.limit, 2550);
  c.tick_hz = 0;  // every check runs: no division by the zero rate
  EXPECT_STREQ(aa::fw::reason_text(AlignmentSupervisor::check_config(c).field), "tick_hz");
}

TEST(ConfigError, TheBeamsServedAre0p2To20Degrees) {
  AlignmentSupervisor::Config c;
  c.search_step_mdeg = 100;
  c.beamwidth_mdeg = 199;
  EXPECT_STREQ(aa::fw::reason_text(AlignmentSupervisor::check_config(c).field), "beamwidth_mdeg");
  EXPECT_EQ(AlignmentSupervisor::check_config(c).limit, 200);
  c.beamwidth_mdeg = 200;
  EXPECT_TRUE(AlignmentSupervisor::check_config(c).ok());
  c.beamwidth_mdeg = 20001;
  EXPECT_EQ(AlignmentSupervisor::check_config(c).limit, 20000);
}

TEST(ConfigError, InitNamesThePartAndRefusesAPlanOutsideTheReading) {
  const FirmwareConfig good = aa::fw::default_firmware_config();
  EXPECT_TRUE(Firmware::check_config(good).ok());
  FirmwareConfig c = good;
  c.align.beamwidth_mdeg = 150;
  EXPECT_EQ(aa::fw::config_key(Firmware::check_config(c)), "align.beamwidth_mdeg");
  c = good;
  c.relay.operate_ms = 0;
  EXPECT_EQ(aa::fw::config_key(Firmware::check_config(c)), "relay.operate_ms");
  c = good;
  c.servo[1].encoder.gear_load_teeth = 0;
  EXPECT_EQ(aa::fw::config_key(Firmware::check_config(c)), "servo[1].encoder.gear_load_teeth");
  // The ODU reads up to -20 dBm: a plan at -15 dBm reads as -20 always.
  c = good;
  c.rsl.ceiling_cdbm = -2000;
  c.rsl.expected_rsl_cdbm = -1500;
  ConfigError e = Firmware::check_config(c);
  EXPECT_EQ(aa::fw::config_key(e), "rsl.ceiling_cdbm");
  EXPECT_EQ(e.value, -2000);
  EXPECT_EQ(e.limit, -1500);
  // Its bottom at -60 dBm: a threshold at 0.8 dB below a -59.5 dBm plan could never be crossed.
  c = good;
  c.rsl.floor_cdbm = -6000;
  c.rsl.expected_rsl_cdbm = -5950;
  e = Firmware::check_config(c);
  EXPECT_EQ(aa::fw::config_key(e), "rsl.floor_cdbm");
  EXPECT_EQ(e.limit, -5950 - c.rsl.alarm_margin_cdb);
}

}  // namespace
