// Hostile gains: a sweep of gain sets inside the decoder's ranges, then a
// GOTO to either soft limit. Whatever gains the firmware accepts, the joint
// stays within the soft limit plus kLimitToleranceDeg (docs/faults.md,
// "Limit guard"), no limit fault is raised and no hard stop is touched; a
// refused set says why (unstable gains are refused).
// (Issue 10, item 1: kp 8 V/deg, ti 0.1 s took q1 to -45.09 deg.)
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "aa/hal/channels.hpp"
#include "aa/sil/firmware_host.hpp"
#include "aamsg/command_ack_t.hpp"
#include "aamsg/command_t.hpp"

namespace aa::sil {
namespace {

// The in-position window: a goto to the limit itself may settle this far past it.
constexpr double kLimitToleranceDeg = 0.01;
constexpr double kSoftLimitDeg = 44.0;

struct Gains {
  int32_t kp_mv_per_deg;
  int32_t ti_ms;
  int32_t td_ms;
};

struct Outcome {
  bool gains_accepted = false;
  std::string reason;
  double max_abs_q_deg = 0.0;  // of the commanded axis
  uint32_t limit_faults = 0;
  int hard_stop_contacts = 0;
};

aamsg::command_t command(int32_t seq, int8_t kind) {
  aamsg::command_t c{};
  c.seq = seq;
  c.kind = kind;
  return c;
}

// One axis, starting 6 deg inside the limit on `side`: SET_GAINS, then a GOTO
// to the limit, until it has settled (2 s at most).
// The antenna pattern makes a World and its firmware configuration slow to
// build: each start is built once and copied.
struct Start {
  sim::World world;
  fw::FirmwareConfig config;
};
const Start& start(int axis, int side) {
  static std::optional<Start> starts[2][2];
  std::optional<Start>& s = starts[axis][side > 0 ? 1 : 0];
  if (!s) {
    sim::ScenarioConfig scenario;
    (axis == 0 ? scenario.mount.q1_init_deg : scenario.mount.q2_init_deg) = side * (kSoftLimitDeg - 6.0);
    scenario.sim.duration_s = 1e6;
    sim::World world(scenario);
    s.emplace(Start{world, firmware_config_for(scenario)});
  }
  return *s;
}

Outcome run(const Gains& gains, int axis, int side) {
  sim::World world = start(axis, side).world;
  FirmwareHost host(world, start(axis, side).config);
  EXPECT_TRUE(host.ok());

  aamsg::command_t set = command(1, aamsg::command_t::KIND_SET_GAINS);
  set.axis = static_cast<int8_t>(axis);
  set.kp_mv_per_deg = gains.kp_mv_per_deg;
  set.ti_ms = gains.ti_ms;
  set.td_ms = gains.td_ms;
  aamsg::command_t go = command(2, aamsg::command_t::KIND_GOTO);
  go.q_mdeg[axis] = side * static_cast<int32_t>(kSoftLimitDeg * 1000);
  host.send(set);
  host.send(go);

  Outcome out;
  // 2 s at most; a move that has settled is watched 0.5 s more (a joint can
  // coast on after in-position).
  const int steps = static_cast<int>(2.0 / world.step_s());
  const int watch_steps = static_cast<int>(0.5 / world.step_s());
  int idle_steps = 0;
  for (int i = 0; i < steps && idle_steps < watch_steps; ++i) {
    const bool idle = host.firmware().motion() == fw::Motion::idle && !host.firmware().servo(hal::Axis::q1).wants_drive() &&
                      !host.firmware().servo(hal::Axis::q2).wants_drive();
    idle_steps = i > 100 && idle ? idle_steps + 1 : 0;  // commands are read at 100 Hz
    for (const auto& frame : host.step()) {
      if (frame.channel != static_cast<uint8_t>(hal::Channel::command_ack)) continue;
      aamsg::command_ack_t ack;
      if (ack.decode(frame.bytes.data(), 0, static_cast<int>(frame.bytes.size())) <= 0 || ack.seq != 1) continue;
      out.gains_accepted = ack.result == aamsg::command_ack_t::RESULT_ACCEPTED;
      out.reason = ack.reason;
    }
    out.max_abs_q_deg = std::max(out.max_abs_q_deg, std::fabs(world.truth().q_deg[axis]));
  }
  out.limit_faults = host.firmware().faults().record(fw::FaultKind::limit).raised;
  out.hard_stop_contacts = world.truth().hard_stop_contacts;
  return out;
}

// 7 x 5 x 4 = 140 sets across the ranges the decoder takes (kp 1 mV/deg ..
// 1000 V/deg, ti 0 .. 60 s, td 0 .. 10 s), the worst ones among them.
std::vector<Gains> sweep() {
  std::vector<Gains> sets;
  for (const int32_t kp : {100, 500, 2000, 8000, 30000, 100000, 1000000}) {
    for (const int32_t ti : {0, 10, 100, 1000, 60000}) {
      for (const int32_t td : {0, 10, 200, 10000}) sets.push_back({kp, ti, td});
    }
  }
  return sets;
}

TEST(GainSweep, NoAcceptedGainsDriveAJointPastItsSoftLimit) {
  int accepted = 0;
  double worst_deg = 0.0;
  for (const Gains& g : sweep()) {
    for (const int axis : {0, 1}) {
      for (const int side : {1, -1}) {
        const Outcome o = run(g, axis, side);
        const std::string what = "kp " + std::to_string(g.kp_mv_per_deg) + " mV/deg, ti " + std::to_string(g.ti_ms) +
                                 " ms, td " + std::to_string(g.td_ms) + " ms, axis " + std::to_string(axis) +
                                 ", side " + std::to_string(side);
        EXPECT_EQ(o.gains_accepted, o.reason.empty()) << what;
        if (o.gains_accepted) ++accepted;
        worst_deg = std::max(worst_deg, o.max_abs_q_deg);
        EXPECT_LE(o.max_abs_q_deg, kSoftLimitDeg + kLimitToleranceDeg) << what;
        EXPECT_EQ(o.limit_faults, 0u) << what;
        EXPECT_EQ(o.hard_stop_contacts, 0) << what;
      }
    }
  }
  EXPECT_GT(accepted, 100);
  RecordProperty("accepted_runs", accepted);
  RecordProperty("worst_abs_q_mdeg", static_cast<int>(std::lround(worst_deg * 1000)));
  std::printf("gain sweep: %d of %zu runs with accepted gains, worst |q| %.4f deg\n", accepted, sweep().size() * 4,
              worst_deg);
}

// The gains: refused on both axes, with the reason.
TEST(GainSweep, GainsThatMakeTheLoopUnstableAreRefusedWithAReason) {
  for (const Gains g : {Gains{8000, 100, 0}, Gains{500, 10, 0}}) {
    for (const int axis : {0, 1}) {
      const Outcome o = run(g, axis, 1);
      EXPECT_FALSE(o.gains_accepted) << g.kp_mv_per_deg << " " << g.ti_ms << " axis " << axis;
      EXPECT_NE(o.reason.find("unstable"), std::string::npos) << o.reason;
    }
  }
  // The firmware's own defaults pass (horizontal: kp 30.7 V/deg, ti 1 s, td 0.22 s).
  EXPECT_TRUE(run({30700, 1000, 217}, 0, 1).gains_accepted);
}

}  // namespace
}  // namespace aa::sil
