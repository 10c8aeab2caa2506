// Hostile scenarios for the world (issue 10, items 14-16): event lists far
// longer than a run, 10^5 events, overlapping power losses. ctest label "abuse".
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "aa/sil/firmware_host.hpp"
#include "aa/sim/disturbances.hpp"
#include "aa/sim/scenario.hpp"
#include "aa/sim/world.hpp"

namespace aa::sim {
namespace {

constexpr double kStepS = 0.001;

Event gusty_wind(double t_s, double duration_s) {
  Event e;
  e.kind = EventKind::wind;
  e.t_s = t_s;
  e.duration_s = duration_s;
  e.amplitude_deg = 0.05;
  e.frequency_hz = 0.8;
  e.gust_amplitude_deg = 0.1;
  e.gust_rate_per_min = 60.0;
  e.gust_duration_s = 4.0;
  return e;
}

// Item 14: 100 winds blowing for a week each, gusts 60/min, in a 1 s run: the
// gusts drawn are those of the run (about 100: one a second each), not the
// week's 60 million that took 2.1 GB.
TEST(WorldAbuse, GustsAreDrawnForTheRunNotForTheWholeEvent) {
  std::vector<Event> events;
  for (int i = 0; i < 100; ++i) events.push_back(gusty_wind(0.0, 604800.0));
  Disturbances d(events, 1);
  for (int i = 0; i <= 1000; ++i) d.advance_to(i * kStepS);
  EXPECT_EQ(d.events_under_way(), 100u);
  EXPECT_GT(d.gusts_drawn(), 50u);  // Poisson, mean 1 per wind and second: 100 +- 10
  EXPECT_LT(d.gusts_drawn(), 200u);
}

// The gusts of the first seconds are the same however long the wind blows on
// (one stream per wind): a longer event or run changes nothing before.
TEST(WorldAbuse, GustsSoFarDoNotDependOnTheEventsLength) {
  const auto base_az_at_10s = [](double duration_s) {
    Disturbances d({gusty_wind(0.0, duration_s), gusty_wind(0.5, duration_s)}, 7);
    for (int i = 0; i <= 10000; ++i) d.advance_to(i * kStepS);
    return d.base_rotation().az_deg;
  };
  EXPECT_EQ(base_az_at_10s(60.0), base_az_at_10s(604800.0));
}

// Item 15: 10^5 events, given in no order, each fires at the first step at
// or after its time, exactly once; the readings are the sum of the fired ones.
TEST(WorldAbuse, HundredThousandEventsFireAtTheirTicksInOrder) {
  constexpr int kEvents = 100000;
  constexpr int kSteps = 60000;  // 60 s at 1 kHz
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<int> tick(0, kSteps);
  std::vector<int> slips_at(kSteps + 1, 0);
  std::vector<int> far_slips_at(kSteps + 1, 0);
  std::vector<Event> events;
  for (int i = 0; i < kEvents; ++i) {
    Event e;
    const int k = tick(rng);
    e.kind = i % 2 == 0 ? EventKind::slip : EventKind::far_slip;
    e.t_s = k * kStepS;
    e.az_deg = 1.0;  // whole degrees: the sums are exact
    e.el_deg = -2.0;
    (i % 2 == 0 ? slips_at : far_slips_at)[static_cast<std::size_t>(k)]++;
    events.push_back(e);
  }
  // A rain that starts and ends among them.
  Event rain;
  rain.kind = EventKind::rain;
  rain.t_s = 20.0;
  rain.duration_s = 10.0;
  rain.rate_mm_h = 25.0;
  events.push_back(rain);
  Disturbances d(events, 1);
  int slips = 0;
  int far_slips = 0;
  for (int k = 0; k <= kSteps; ++k) {
    const double t_s = k * kStepS;
    d.advance_to(t_s);
    slips += slips_at[static_cast<std::size_t>(k)];
    far_slips += far_slips_at[static_cast<std::size_t>(k)];
    ASSERT_EQ(d.base_rotation().az_deg, slips) << "step " << k;
    ASSERT_EQ(d.base_rotation().el_deg, -2.0 * slips) << "step " << k;
    ASSERT_EQ(d.far_rotation().az_deg, far_slips) << "step " << k;
    ASSERT_EQ(d.rain_rate_mm_h(), t_s >= 20.0 && t_s <= 30.0 ? 25.0 : 0.0) << "step " << k;
  }
  EXPECT_EQ(slips + far_slips, kEvents);
  EXPECT_EQ(d.events_under_way(), 0u);
}

// Events are taken from the queue in time order, whatever the file order:
// a drift given after a later slip still starts at its own time.
TEST(WorldAbuse, EventsListedOutOfOrderStartAtTheirOwnTimes) {
  Event slip;
  slip.kind = EventKind::slip;
  slip.t_s = 5.0;
  slip.az_deg = 1.0;
  Event drift;
  drift.kind = EventKind::drift;
  drift.t_s = 1.0;
  drift.duration_s = 2.0;
  drift.az_dps = 0.5;
  Disturbances d({slip, drift}, 1);
  d.advance_to(0.5);
  EXPECT_EQ(d.base_rotation().az_deg, 0.0);
  d.advance_to(2.0);
  EXPECT_DOUBLE_EQ(d.base_rotation().az_deg, 0.5);
  d.advance_to(4.0);
  EXPECT_DOUBLE_EQ(d.base_rotation().az_deg, 1.0);  // the drift is over: its whole turn stays
  EXPECT_EQ(d.events_under_way(), 0u);
  d.advance_to(5.0);
  EXPECT_DOUBLE_EQ(d.base_rotation().az_deg, 2.0);
}

// Item 16: a power loss at 1 s for 10 s and another at 2 s for 1 s are one
// outage from 1 s to 11 s with one boot at 11 s. It was: the second deferred
// to 11 s, the supply back at 12.001 s and two boots.
TEST(WorldAbuse, OverlappingPowerLossesMergeIntoOneOutage) {
  ScenarioConfig config = parse_scenario(R"(
[sim]
duration_s = 15.0
[[event]]
kind = "power_loss"
t_s = 1.0
duration_s = 10.0
[[event]]
kind = "power_loss"
t_s = 2.0
duration_s = 1.0
)", "overlap.toml");
  validate(config);
  World world(config);
  sil::FirmwareHost host(world, sil::firmware_config_for(config));
  ASSERT_TRUE(host.ok());
  // The supply as the host leaves it for the coming step, at the step's start.
  double off_from_s = -1.0;
  double back_s = -1.0;
  int outages = 0;
  bool was_powered = true;
  while (world.time_s() < 15.0 - 1e-9) {
    const double now_s = world.time_s();
    host.step();
    const bool powered = host.powered();  // as the host had it for the step just run
    EXPECT_EQ(world.truth().powered, powered);  // the truth of the step carries it
    if (!powered && was_powered) {
      ++outages;
      off_from_s = now_s;
    }
    if (powered && !was_powered) back_s = now_s;
    was_powered = powered;
  }
  EXPECT_EQ(outages, 1);
  EXPECT_NEAR(off_from_s, 1.0, 1e-9);
  EXPECT_NEAR(back_s, 11.0, 1e-9);
  EXPECT_EQ(host.restarts(), 1);
}

// A loss that starts while a longer one is off and ends after it extends it.
TEST(WorldAbuse, ALossOverlappingTheEndExtendsTheOutage) {
  ScenarioConfig config = parse_scenario(R"(
[sim]
duration_s = 10.0
[[event]]
kind = "power_loss"
t_s = 1.0
duration_s = 2.0
[[event]]
kind = "fault"
fault = "brownout"
t_s = 2.5
duration_s = 1.5
)", "extend.toml");
  World world(config);
  sil::FirmwareHost host(world, sil::firmware_config_for(config));
  double back_s = -1.0;
  bool was_powered = true;
  while (world.time_s() < 6.0 - 1e-9) {
    const double now_s = world.time_s();
    host.step();
    if (host.powered() && !was_powered) back_s = now_s;
    was_powered = host.powered();
  }
  EXPECT_NEAR(back_s, 4.0, 1e-9);  // 2.5 + 1.5, not 3 and again
  EXPECT_EQ(host.restarts(), 1);
}

}  // namespace
}  // namespace aa::sim
