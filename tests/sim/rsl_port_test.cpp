// The RSL test port end to end: the simulated ODU produces codes through the
// TRUE mapping (rsl.* keys), the firmware converts them with the NOMINAL one
// firmware_config_for hands it; and a refusal reads in the scenario's terms.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "aa/fw/firmware.hpp"
#include "aa/fw/rsl_monitor.hpp"
#include "aa/plant/rsl_sensor.hpp"
#include "aa/sil/config_refusal.hpp"
#include "aa/sil/firmware_host.hpp"
#include "aa/sim/scenario.hpp"

namespace aa::sil {
namespace {

sim::ScenarioConfig scenario_with(const std::vector<std::string>& overrides) {
  sim::ScenarioConfig c = sim::parse_scenario(sim::default_scenario_toml(), "<built-in default>");
  for (const auto& o : overrides) sim::apply_override(c, o);
  sim::validate(c);
  return c;
}

// A sensor that reads the true level exactly (no lag, noise or steps).
plant::RslSensorModel ideal_sensor(const sim::ScenarioConfig& c) {
  plant::RslSensorParams p = c.rsl;
  p.agc_tau_s = 0.0;
  p.noise_db_rms = 0.0;
  p.resolution_db = 0.0;
  return plant::RslSensorModel(p, 1);
}

// The firmware's level for the sensor's code at a true level, cdBm.
int32_t firmware_cdbm(const sim::ScenarioConfig& c, double level_dbm) {
  plant::RslSensorModel sensor = ideal_sensor(c);
  sensor.step(0.001, level_dbm);
  return fw::port_cdbm_from_code(sensor.sample().code, firmware_config_for(c).rsl.adc);
}

TEST(RslPort, ASlopeErrorOfPlus10PercentScalesA3dBDropTo3p3dB) {
  for (const auto& [pct, drop_cdb] : {std::pair{"10", 330.0}, std::pair{"-10", 270.0}, std::pair{"0", 300.0}}) {
    for (const double from_dbm : {-40.0, -65.0}) {
      const auto c = scenario_with({std::string("rsl.slope_error_pct=") + pct});
      // Two codes of 2.44 cdB each, and the cdB rounding of each level.
      EXPECT_NEAR(firmware_cdbm(c, from_dbm) - firmware_cdbm(c, from_dbm - 3.0), drop_cdb, 2 * 1.23 + 1)
          << pct << " % from " << from_dbm << " dBm";
    }
  }
}

TEST(RslPort, TheDefaultScenarioMapsLikeTheFixedMappingBefore) {
  const auto c = scenario_with({});
  const hal::RslAdcMapping nominal = firmware_config_for(c).rsl.adc;
  const hal::RslAdcMapping fixed{};
  EXPECT_EQ(nominal.full_scale_uv, fixed.full_scale_uv);
  EXPECT_EQ(nominal.bits, fixed.bits);
  EXPECT_EQ(nominal.slope_uv_per_db, fixed.slope_uv_per_db);
  EXPECT_EQ(nominal.zero_cdbm, fixed.zero_cdbm);
  EXPECT_EQ(nominal.attenuator_cdb, 0);
  for (double dbm = -112.0; dbm <= -8.0; dbm += 0.0137) {
    // code = round((rsl - (-110 dBm)) * 4095 / 100 dB), clamped: the mapping before it was configurable.
    const double before = std::clamp(std::round((dbm * 100.0 + 11000.0) * 4095.0 / 10000.0), 0.0, 4095.0);
    ASSERT_EQ(plant::RslSensorModel::adc_code_from_dbm(dbm, c.rsl.port), before) << dbm;
  }
}

TEST(RslPort, AnInvertedPortWithAnAttenuatorReadsTheLevelThroughTheSwitches) {
  // Alcatel-like: -25 mV/dB, 0 V at 0 dBm; Harris-like attenuator: 10 dB in above -21, out below -29 dBm.
  const auto c = scenario_with({"rsl.adc_slope_mv_per_db=-25", "rsl.adc_zero_dbm=0", "rsl.attenuator_db=10",
                                "rsl.attenuator_on_dbm=-21", "rsl.attenuator_off_dbm=-29", "rsl.max_dbm=-10"});
  fw::RslMonitor::Config config = firmware_config_for(c).rsl;
  config.expected_rsl_cdbm = -3500;
  fw::RslMonitor monitor;
  ASSERT_EQ(monitor.configure(config), hal::Status::ok);
  plant::RslSensorModel sensor = ideal_sensor(c);
  int switches = 0;
  bool was_in = false;
  // -40 dBm up to -12 dBm and back down, 0.01 dB per 10 ms reading.
  for (int i = 0; i <= 5600; ++i) {
    const double level = -40.0 + 0.01 * (i <= 2800 ? i : 5600 - i);
    for (int ms = 0; ms < 10; ++ms) sensor.step(0.001, level);
    monitor.update(sensor.sample(), hal::Status::ok);
    switches += sensor.attenuator_in() != was_in ? 1 : 0;
    was_in = sensor.attenuator_in();
    ASSERT_EQ(monitor.attenuator_in(), sensor.attenuator_in()) << level;
    ASSERT_NEAR(monitor.latest_cdbm(), level * 100.0, 1.23 + 0.5) << level;
  }
  EXPECT_EQ(switches, 2);
}

TEST(RslPort, ARefusalNamesTheScenarioKeysAndTheReason) {
  const auto refusal = [](const std::vector<std::string>& overrides) {
    const fw::ConfigError e = fw::Firmware::check_config(firmware_config_for(scenario_with(overrides)));
    return e.ok() ? std::string("ok") : scenario_refusal(e);
  };
  EXPECT_EQ(refusal({}), "ok");
  // Either axis' servo field names that axis' keys.
  const fw::ConfigError teeth = fw::in_part(fw::ConfigPart::servo1, fw::check_range(fw::ConfigField::encoder_gear_load_teeth, 20000, 1, 10000));
  EXPECT_EQ(scenario_refusal(teeth), "motors.v.gear_load_teeth: load gear 20000 teeth is above the firmware's maximum 10000 teeth");
  const fw::ConfigError model =
      fw::in_part(fw::ConfigPart::servo0, fw::check(true, fw::ConfigField::trajectory, fw::ConfigWhy::refused_by_trajectory));
  EXPECT_EQ(scenario_refusal(model),
            "motors.h.* (the identified model): axis model is refused by the trajectory generator (model, voltage or rate)");
  EXPECT_EQ(refusal({"antenna.diameter_m=1.8", "link.frequency_ghz=86", "link.distance_km=30"}),
            "antenna.diameter_m, link.frequency_ghz, antenna.taper_p: beamwidth 0.141 deg is below the firmware's minimum 0.2 deg");
  // SIAE's 117 mV/dB with 0 V at -60 dBm on the 2.5 V ADC spans -60 .. -38.6 dBm: the -33.5 dBm plan is above it.
  const std::string steep = refusal({"rsl.adc_slope_mv_per_db=117", "rsl.adc_zero_dbm=-60"});
  EXPECT_NE(steep.find("rsl.adc_slope_mv_per_db, rsl.adc_zero_dbm, rsl.adc_full_scale_v: planned RSL -33.54 dBm is above"),
            std::string::npos)
      << steep;
}

}  // namespace
}  // namespace aa::sil
