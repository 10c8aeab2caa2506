// The harm meter: the firmware's own motion against the counterfactual of
// holding the joints where they were when the supervisor left monitor.
#include <gtest/gtest.h>

#include "aa/sil/alignment_metrics.hpp"
#include "aa/sim/world.hpp"

namespace aa::sil {
namespace {

// No noise; the receiver threshold 3 dB under the nominal RSL, so a few
// tenths of a degree of our own motion take the link down.
sim::ScenarioConfig tight_link() {
  sim::ScenarioConfig config = sim::parse_scenario("", "test");
  config.rsl.noise_db_rms = 0.0;
  config.link.rx_threshold_dbm = plant::LinkBudget(config.link).nominal_rsl_dbm() - 3.0;
  return config;
}

void run_for(sim::World& world, HarmMeter& meter, fw::AlignMode mode, double seconds) {
  const double end_s = world.time_s() + seconds;
  while (world.time_s() < end_s - 1e-9) {
    world.step();
    meter.observe(world, mode);
  }
}

TEST(HarmMeter, OwnMotionOffThePeakIsASelfInflictedOutage) {
  sim::World world(tight_link());
  HarmMeter meter;
  run_for(world, meter, fw::AlignMode::monitor, 0.1);
  // The supervisor leaves monitor, then drives q1 off the link until it is down.
  run_for(world, meter, fw::AlignMode::acquire, 0.001);
  world.set_driver(hal::DriveMode::forward, hal::kDutyFullQ15);
  double down_since_s = -1.0;
  while (down_since_s < 0 || world.time_s() < down_since_s + 0.2) {
    world.step();
    meter.observe(world, fw::AlignMode::acquire);
    if (down_since_s < 0 && world.truth().rsl_true_dbm < world.config().link.rx_threshold_dbm) down_since_s = world.time_s();
    ASSERT_LT(world.time_s(), 30.0) << "q1 never took the link down";
  }
  world.set_driver(hal::DriveMode::brake, 0);
  run_for(world, meter, fw::AlignMode::acquire, 1.5);
  EXPECT_NEAR(meter.q_hold_deg(0), 0.0, 1e-9);
  EXPECT_NEAR(meter.hold_loss_db(world), 0.0, 1e-6);  // holding would have kept the peak
  EXPECT_GT(pointing_loss_db(world), 3.0);
  // Down from down_since_s until now: all of it the motion's doing.
  EXPECT_NEAR(meter.self_inflicted_outage_s(), world.time_s() - down_since_s, 0.01);
  EXPECT_GT(meter.self_inflicted_outage_s(), kHarmOutageBoundS);
  EXPECT_TRUE(meter.harmed(world));
}

TEST(HarmMeter, RainAloneIsNoSelfInflictedOutage) {
  sim::ScenarioConfig config = tight_link();
  sim::Event rain;
  rain.kind = sim::EventKind::rain;
  rain.t_s = 0.5;
  rain.rate_mm_h = 20.0;  // ~11 dB on the 2 km hop: down by itself
  rain.duration_s = 3.0;
  config.events.push_back(rain);
  sim::World world(config);
  HarmMeter meter;
  run_for(world, meter, fw::AlignMode::monitor, 1.0);
  ASSERT_LT(world.truth().rsl_true_dbm, config.link.rx_threshold_dbm);
  run_for(world, meter, fw::AlignMode::verify, 2.0);  // the firmware probes, the joints stay
  EXPECT_DOUBLE_EQ(meter.self_inflicted_outage_s(), 0.0);
  EXPECT_FALSE(meter.harmed(world));
}

TEST(HarmMeter, EndingWorseThanHoldingIsHarmEvenWithoutAnOutage) {
  sim::ScenarioConfig config = tight_link();
  config.link.rx_threshold_dbm -= 40.0;  // no outage possible here
  sim::World world(config);
  HarmMeter meter;
  run_for(world, meter, fw::AlignMode::monitor, 0.1);
  world.set_driver(hal::DriveMode::forward, hal::kDutyFullQ15);
  while (pointing_loss_db(world) < 1.0) {
    world.step();
    meter.observe(world, fw::AlignMode::peak);
    ASSERT_LT(world.time_s(), 30.0);
  }
  world.set_driver(hal::DriveMode::brake, 0);
  run_for(world, meter, fw::AlignMode::monitor, 0.5);
  EXPECT_DOUBLE_EQ(meter.self_inflicted_outage_s(), 0.0);
  EXPECT_GT(pointing_loss_db(world), meter.hold_loss_db(world) + kHarmFinalLossDb);
  EXPECT_TRUE(meter.harmed(world));
}

}  // namespace
}  // namespace aa::sil
