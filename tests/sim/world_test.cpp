// The world as a whole: disturbances reach the link the way the models say.
#include "aa/sim/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "aa/plant/link.hpp"
#include "aa/sim/open_loop_drive.hpp"

namespace aa::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

ScenarioConfig quiet_config(double duration_s) {
  ScenarioConfig config = parse_scenario("", "test");
  config.sim.duration_s = duration_s;
  config.rsl.noise_db_rms = 0.0;
  return config;
}

// A scenario from TOML text, without reading noise.
ScenarioConfig quiet_scenario(const char* toml) {
  ScenarioConfig config = parse_scenario(toml, "test");
  config.rsl.noise_db_rms = 0.0;
  return config;
}

void run_until(World& world, double t_s) {
  while (world.time_s() < t_s - 1e-9) world.step();
}

TEST(World, StartsAlignedAtNominalRsl) {
  World world(quiet_config(1));
  EXPECT_NEAR(world.truth().pointing_error_deg, 0.0, 1e-9);
  EXPECT_NEAR(world.truth().rsl_true_dbm, world.link().nominal_rsl_dbm(), 1e-3);  // pattern table vs peak formula
}

TEST(World, RainLowersRslByP838WithoutPointingChange) {
  ScenarioConfig config = quiet_config(10);
  Event rain;
  rain.kind = EventKind::rain;
  rain.t_s = 2.0;
  rain.rate_mm_h = 25.0;
  rain.duration_s = 6.0;
  config.events.push_back(rain);
  World world(config);
  run_until(world, 1.0);
  const double dry_dbm = world.truth().rsl_true_dbm;
  const double dry_error_deg = world.truth().pointing_error_deg;
  run_until(world, 5.0);
  const double p838_db = 0.4108 * std::pow(25.0, 0.8779) * 2.0;  // k R^alpha x 2 km, horizontal
  EXPECT_NEAR(p838_db, 13.8, 0.1);  // 6.9 dB/km x 2 km
  EXPECT_NEAR(dry_dbm - world.truth().rsl_true_dbm, p838_db, 1e-9);
  EXPECT_DOUBLE_EQ(world.truth().pointing_error_deg, dry_error_deg);
  run_until(world, 9.0);
  EXPECT_NEAR(world.truth().rsl_true_dbm, dry_dbm, 1e-9);  // and it ends
}

TEST(World, SlipOfTwoDegreesLowersRslAsThePatternPredicts) {
  ScenarioConfig config = quiet_config(3);
  Event slip;
  slip.kind = EventKind::slip;
  slip.t_s = 1.0;
  slip.az_deg = 2.0;
  config.events.push_back(slip);
  World world(config);
  run_until(world, 0.5);
  const double before_dbm = world.truth().rsl_true_dbm;
  run_until(world, 2.0);
  EXPECT_NEAR(world.truth().pointing_error_deg, 2.0, 1e-9);
  const double predicted_db = world.antenna().peak_gain_dbi() - world.antenna().gain_dbi(2.0 * kDegToRad);
  EXPECT_GT(predicted_db, 10.0);  // 2 deg is past the half-power width of the 0.3 m dish
  EXPECT_NEAR(before_dbm - world.truth().rsl_true_dbm, predicted_db, 1e-3);
  // Turning q1 back by the slip restores the link exactly.
  ScenarioConfig corrected = config;
  corrected.mount.q1_init_deg = -2.0;
  World world2(corrected);
  run_until(world2, 2.0);
  EXPECT_NEAR(world2.truth().pointing_error_deg, 0.0, 1e-9);
}

// The far-end dish (its own size and taper, not ours) turned by a far_slip:
// the RSL drops by the far pattern's loss at the turn, and our own pointing
// is untouched (the line of sight does not move).
TEST(World, FarSlipLowersRslByTheFarPatternsLossAndLeavesOurPointing) {
  const ScenarioConfig config = quiet_scenario(R"(
event = [{ kind = "far_slip", t_s = 1.0, el_deg = 0.8 }]
[link]
far_diameter_m = 0.6
far_taper_p = 2
)");
  World world(config);
  run_until(world, 0.5);
  const PlantTruth before = world.truth();
  EXPECT_DOUBLE_EQ(before.far_loss_db, 0.0);
  run_until(world, 2.0);
  const PlantTruth& after = world.truth();
  const plant::AntennaPattern far({0.6, config.link.remote_antenna.efficiency, 2, config.link.remote_antenna.scatter_floor_dbi},
                                  config.link.frequency_ghz * 1e9);
  const double far_loss_db = far.gain_dbi(0.0) - far.gain_dbi(0.8 * kDegToRad);
  EXPECT_GT(far_loss_db, 1.0);   // 0.8 deg is a real part of the 0.6 m dish's ~1.2 deg beam
  EXPECT_LT(far_loss_db, 10.0);  // and inside its main lobe
  EXPECT_NEAR(after.far_pointing_error_deg, 0.8, 1e-9);
  EXPECT_NEAR(after.far_loss_db, far_loss_db, 1e-9);
  EXPECT_NEAR(before.rsl_true_dbm - after.rsl_true_dbm, far_loss_db, 1e-9);
  EXPECT_DOUBLE_EQ(after.pointing_error_deg, before.pointing_error_deg);
  EXPECT_DOUBLE_EQ(after.rx_gain_dbi, before.rx_gain_dbi);
}

TEST(World, FarEndPointingErrorAtStartCostsItsPatternLoss) {
  ScenarioConfig config = quiet_config(1);
  config.link.far_pointing_az_deg = 0.5;
  World world(config);
  const double far_loss_db = world.far_antenna().gain_dbi(0.0) - world.far_antenna().gain_dbi(0.5 * kDegToRad);
  EXPECT_GT(far_loss_db, 0.5);
  EXPECT_NEAR(world.truth().far_pointing_error_deg, 0.5, 1e-9);
  EXPECT_NEAR(world.link().nominal_rsl_dbm() - world.truth().rsl_true_dbm, far_loss_db, 1e-3);  // table vs formula
}

// The counterfactual of a move: the RSL the link would have with the joints
// elsewhere, now, is what a world started with the joints there has.
TEST(World, RslAtJointsIsTheRslOfTheJointsThereUnderTheSameDisturbances) {
  const ScenarioConfig config = quiet_scenario(R"(
[[event]]
kind = "slip"
t_s = 1.0
az_deg = 1.2
el_deg = -0.5
[[event]]
kind = "rain"
t_s = 0.5
rate_mm_h = 30.0
duration_s = 2.0
[[event]]
kind = "far_slip"
t_s = 1.5
az_deg = 0.3
)");
  World world(config);
  run_until(world, 2.0);
  EXPECT_DOUBLE_EQ(world.rsl_at_joints_dbm(0.0, 0.0), world.truth().rsl_true_dbm);  // the joints where they are
  EXPECT_DOUBLE_EQ(world.rx_gain_at_joints_dbi(0.0, 0.0), world.truth().rx_gain_dbi);
  ScenarioConfig moved = config;
  moved.mount.q1_init_deg = -0.7;
  moved.mount.q2_init_deg = 0.4;
  World there(moved);
  run_until(there, 2.0);
  EXPECT_NEAR(world.rsl_at_joints_dbm(-0.7, 0.4), there.truth().rsl_true_dbm, 1e-9);
  EXPECT_GT(world.rsl_at_joints_dbm(-0.7, 0.4) - world.truth().rsl_true_dbm, 1.0);  // nearer the far end: better
}

TEST(World, OpenLoopDriveSwitchesTheRelayColdAndMovesOnlyTheSelectedAxis) {
  ScenarioConfig config = quiet_config(4);
  config.drives = {{0.0, DriveAxis::az, 7.2, 0}, {1.0, DriveAxis::el, -7.2, 0}, {2.0, DriveAxis::az, 0.0, 0}};
  World world(config);
  OpenLoopDrive drive(config.drives);
  while (world.time_s() < 1.0 - 1e-9) {
    drive.apply(world);
    world.step();
  }
  const double q1_at_1s = world.truth().q_deg[0];
  EXPECT_GT(q1_at_1s, 5.0);
  EXPECT_NEAR(world.truth().q_deg[1], 0.0, 1e-12);
  while (world.time_s() < 2.0 - 1e-9) {
    drive.apply(world);
    world.step();
  }
  EXPECT_LT(world.truth().q_deg[1], -3.0);
  EXPECT_GT(world.truth().q_deg[0], q1_at_1s);  // coasts on after being disconnected
  while (world.time_s() < 4.0 - 1e-9) {
    drive.apply(world);
    world.step();
  }
  EXPECT_EQ(world.truth().relay_transfers, 2);
  EXPECT_EQ(world.truth().hot_switches, 0);
}

TEST(World, DrivingIntoTheStopNeverPassesIt) {
  ScenarioConfig config = quiet_config(5);
  config.drives = {{0.0, DriveAxis::az, 7.2, 0}};
  World world(config);
  OpenLoopDrive drive(config.drives);
  double max_q1_deg = 0.0;
  bool limit_seen = false;
  while (world.time_s() < 5.0 - 1e-9) {
    drive.apply(world);
    world.step();
    max_q1_deg = std::max(max_q1_deg, world.truth().q_deg[0]);
    limit_seen = limit_seen || (world.limit_switches() & hal::kLimitQ1High);
  }
  EXPECT_TRUE(limit_seen);
  EXPECT_LE(max_q1_deg, config.mount.travel.hard_stop_deg + 1e-9);
  EXPECT_EQ(world.truth().hard_stop_contacts, 1);
}

TEST(World, WindSwaysTheBaseAroundZeroAndStops) {
  ScenarioConfig config = quiet_config(20);
  Event wind;
  wind.kind = EventKind::wind;
  wind.t_s = 0.0;
  wind.amplitude_deg = 0.4;
  wind.frequency_hz = 0.5;
  wind.duration_s = 10.0;
  config.events.push_back(wind);
  World world(config);
  double max_az_deg = 0.0;
  double min_az_deg = 0.0;
  while (world.time_s() < 10.0) {
    world.step();
    max_az_deg = std::max(max_az_deg, world.truth().base.az_deg);
    min_az_deg = std::min(min_az_deg, world.truth().base.az_deg);
  }
  EXPECT_NEAR(max_az_deg, 0.4, 1e-3);
  EXPECT_NEAR(min_az_deg, -0.4, 1e-3);
  run_until(world, 12.0);
  EXPECT_DOUBLE_EQ(world.truth().base.az_deg, 0.0);
}

}  // namespace
// The link's evaluation is kept while its inputs stand still (at rest, a
// steady base): it still follows every change. Through a move, a rest, wind
// sway, a rain ramp and a far-end drift, every step's truth matches the
// pattern and link evaluated afresh from that step's pointing.
TEST(World, TheKeptLinkEvaluationFollowsEveryChange) {
  ScenarioConfig config = quiet_scenario(R"(
event = [{ kind = "wind", t_s = 3.0, amplitude_deg = 0.3, frequency_hz = 0.5, direction_deg = 30.0, duration_s = 2.0 },
         { kind = "rain", t_s = 4.0, rate_mm_h = 40.0, duration_s = 3.0, ramp_s = 1.0 },
         { kind = "far_slip", t_s = 6.0, az_deg = 0.3 }]
)");
  config.drives = {{0.5, DriveAxis::az, 7.2, 0}, {1.5, DriveAxis::az, 0.0, 0}};
  World world(config);
  OpenLoopDrive drive(config.drives);
  const plant::AntennaPattern far(config.link.remote_antenna, config.link.frequency_ghz * 1e9);
  int moving_steps = 0;
  double last_q1_deg = world.truth().q_deg[0];
  while (world.time_s() < 8.0) {
    drive.apply(world);
    world.step();
    const PlantTruth& t = world.truth();
    if (t.q_deg[0] != last_q1_deg) ++moving_steps;
    last_q1_deg = t.q_deg[0];
    const double gain_dbi = world.antenna().gain_dbi(t.pointing_error_deg * kDegToRad);
    const double far_loss_db = far.gain_dbi(0.0) - far.gain_dbi(t.far_pointing_error_deg * kDegToRad);
    ASSERT_NEAR(t.rx_gain_dbi, gain_dbi, 1e-9) << t.t_s;
    ASSERT_NEAR(t.rx_gain_dbi, world.rx_gain_at_joints_dbi(t.q_deg[0], t.q_deg[1]), 1e-9) << t.t_s;
    ASSERT_NEAR(t.far_loss_db, far_loss_db, 1e-9) << t.t_s;
    ASSERT_DOUBLE_EQ(t.rain_loss_db, world.link().rain_loss_db(t.rain_rate_mm_h)) << t.t_s;
    ASSERT_DOUBLE_EQ(t.rsl_true_dbm, world.link().rsl_dbm(t.rx_gain_dbi, t.rain_rate_mm_h, t.far_loss_db)) << t.t_s;
  }
  EXPECT_GT(moving_steps, 1000);  // the joint moved (and coasted) for a good part of the run
}

}  // namespace aa::sim
