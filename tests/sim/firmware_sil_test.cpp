// The firmware in the loop: commands through its port, the relay, both servos.
#include "aa/sil/firmware_host.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "aa/hal/channels.hpp"
#include "aa/sil/alignment_metrics.hpp"
#include "aamsg/command_ack_t.hpp"

namespace aa::sil {
namespace {

struct Ack {
  int seq;
  int kind;
  bool accepted;
  std::string reason;
  bool operator==(const Ack&) const = default;
};

class Rig {
 public:
  explicit Rig(uint32_t start_ticks = 0, const std::string& toml = "", uint32_t start_cycles = 0)
      : config_(make_config(toml)), world_(config_), host_(world_, firmware_config_for(config_), start_ticks, start_cycles) {}

  void run_s(double seconds) {
    const double end_s = world_.time_s() + seconds;
    while (world_.time_s() < end_s - 1e-9) {
      for (const auto& frame : host_.step()) {
        if (frame.channel != static_cast<uint8_t>(hal::Channel::command_ack)) continue;
        aamsg::command_ack_t ack;
        if (ack.decode(frame.bytes.data(), 0, static_cast<int>(frame.bytes.size())) > 0) {
          acks_.push_back({ack.seq, ack.kind, ack.result == aamsg::command_ack_t::RESULT_ACCEPTED, ack.reason});
        }
      }
      max_q_deg_[0] = std::max(max_q_deg_[0], world_.truth().q_deg[0]);
      max_q_deg_[1] = std::max(max_q_deg_[1], world_.truth().q_deg[1]);
    }
  }
  // Runs until the firmware is idle with both servos at rest (or the limit).
  void run_until_idle(double limit_s) {
    run_s(0.05);  // commands are read at 100 Hz
    const auto& fw = host_.firmware();
    while (world_.time_s() < limit_s && !(fw.motion() == fw::Motion::idle && !fw.servo(hal::Axis::q1).wants_drive() &&
                                           !fw.servo(hal::Axis::q2).wants_drive())) {
      run_s(0.01);
    }
  }
  void send(sim::CommandKind kind, double a = 0, double b = 0, int axis = 0) {
    sim::CommandEntry e;
    e.kind = kind;
    e.q1_deg = a;
    e.q2_deg = b;
    e.delta_deg = a;
    e.kp_v_per_deg = a;
    e.td_s = b;
    e.axis = axis;
    host_.send(to_command(e, next_seq_++));
  }

  sim::World& world() { return world_; }
  FirmwareHost& host() { return host_; }
  const std::vector<Ack>& acks() const { return acks_; }
  double max_q_deg(int axis) const { return max_q_deg_[axis]; }

 private:
  static sim::ScenarioConfig make_config(const std::string& toml) {
    auto config = sim::parse_scenario(toml, "test");
    config.sim.duration_s = 1e6;
    return config;
  }
  sim::ScenarioConfig config_;
  sim::World world_;
  FirmwareHost host_;
  std::vector<Ack> acks_;
  int next_seq_ = 1;
  double max_q_deg_[2] = {-1e9, -1e9};
};

TEST(FirmwareSil, StartsCoastingAndIdle) {
  Rig rig;
  ASSERT_TRUE(rig.host().ok());
  rig.run_s(1.0);
  EXPECT_EQ(rig.host().firmware().motion(), fw::Motion::idle);
  EXPECT_EQ(rig.world().truth().q_deg[0], 0.0);
  EXPECT_EQ(rig.world().truth().q_deg[1], 0.0);
  EXPECT_TRUE(rig.host().firmware().relay().ready());
}

// step() owns the loop's sequence: each step's frames, once, and the world a step on.
TEST(FirmwareSil, StepReturnsEachFrameOnceInTheStepThatSentIt) {
  Rig rig;
  FirmwareHost& host = rig.host();
  int servo_status = 0;
  int acks = 0;
  int ack_steps = 0;
  host.send(to_command(sim::CommandEntry{}, 1));  // a STOP (the entry's default kind)
  for (int i = 0; i < 1000; ++i) {
    const double t0_s = rig.world().time_s();
    const std::vector<hal_sim::Frame>& frames = host.step();
    EXPECT_NEAR(rig.world().time_s() - t0_s, rig.world().step_s(), 1e-12);
    EXPECT_EQ(&frames, &host.telemetry());
    bool acked = false;
    for (const auto& frame : frames) {
      servo_status += frame.channel == static_cast<uint8_t>(hal::Channel::servo_status) ? 1 : 0;
      if (frame.channel == static_cast<uint8_t>(hal::Channel::command_ack)) {
        ++acks;
        acked = true;
      }
    }
    ack_steps += acked ? 1 : 0;
  }
  EXPECT_EQ(servo_status, 20);  // 1 s of 20 Hz telemetry: no frame seen twice, none lost
  EXPECT_EQ(acks, 1);
  EXPECT_EQ(ack_steps, 1);
}

TEST(FirmwareSil, CombinedGotoSwitchesTheRelayOnceAndSettlesBothAxes) {
  Rig rig;
  rig.run_s(0.3);
  rig.send(sim::CommandKind::go_to, 5.0, 3.0);
  rig.run_until_idle(20.0);
  ASSERT_EQ(rig.acks().size(), 1u);
  EXPECT_TRUE(rig.acks()[0].accepted);
  const auto& t = rig.world().truth();
  EXPECT_NEAR(t.q_deg[0], 5.0, 0.02);
  EXPECT_NEAR(t.q_deg[1], 3.0, 0.02);
  EXPECT_EQ(t.relay_transfers, 1);
  EXPECT_EQ(t.hot_switches, 0);
  EXPECT_EQ(t.hard_stop_contacts, 0);
  EXPECT_LT(rig.max_q_deg(0), 5.0 + 0.05);  // no overshoot beyond 1 % of the move
  EXPECT_LT(rig.max_q_deg(1), 3.0 + 0.03);
  EXPECT_LT(rig.world().time_s(), 0.3 + 1.16 + 1.47 + 1.5);  // sum of the bounds plus relay and settling
  rig.run_s(2.0);  // and they stay
  EXPECT_NEAR(rig.world().truth().q_deg[0], 5.0, 0.02);
  EXPECT_NEAR(rig.world().truth().q_deg[1], 3.0, 0.02);
}

// An ideal relay (0 s operate and release, inside the scenario's range) is a
// configuration the firmware takes: its transfer window is at least one tick.
// (Found by scenario_fuzz: aa-sim refused "relay.operate_s = 0".)
TEST(FirmwareSil, AnIdealRelayIsAcceptedAndSwitchesCold) {
  Rig rig(0, "[relay]\noperate_s = 0\nrelease_s = 0\nbounce_s = 0\n");
  ASSERT_TRUE(rig.host().ok());
  rig.run_s(0.3);
  rig.send(sim::CommandKind::go_to, 1.0, 1.0);
  rig.run_until_idle(20.0);
  EXPECT_NEAR(rig.world().truth().q_deg[1], 1.0, 0.02);
  EXPECT_EQ(rig.world().truth().relay_transfers, 1);
  EXPECT_EQ(rig.world().truth().hot_switches, 0);
}

TEST(FirmwareSil, RejectedCommandsAreAcknowledgedAndNothingMoves) {
  Rig rig;
  rig.run_s(0.3);
  rig.send(sim::CommandKind::go_to, 60.0, 0.0);
  rig.send(sim::CommandKind::go_to, 0.0, -45.5);
  rig.send(sim::CommandKind::jog, 50.0, 0.0, 0);
  rig.send(sim::CommandKind::set_gains, 0.0, 0.0, 1);
  const uint8_t garbage[] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  rig.host().send_bytes(garbage, sizeof garbage);
  rig.run_s(1.0);
  ASSERT_EQ(rig.acks().size(), 5u);
  for (const Ack& ack : rig.acks()) {
    EXPECT_FALSE(ack.accepted);
    EXPECT_FALSE(ack.reason.empty());
  }
  EXPECT_EQ(rig.acks()[0].reason, "q1 target beyond the soft limit");
  EXPECT_EQ(rig.acks()[1].reason, "q2 target beyond the soft limit");
  EXPECT_EQ(rig.acks()[2].reason, "jog would pass the soft limit");
  EXPECT_EQ(rig.acks()[3].reason, "kp out of range");
  EXPECT_EQ(rig.acks()[4].seq, -1);
  EXPECT_EQ(rig.acks()[4].reason, "frame is not an aamsg.command_t");
  EXPECT_EQ(rig.world().truth().q_deg[0], 0.0);
  EXPECT_EQ(rig.world().truth().q_deg[1], 0.0);
  EXPECT_EQ(rig.world().truth().relay_transfers, 0);
  EXPECT_EQ(rig.host().firmware().commands_rejected(), 5u);
}

// A horizontal go-to, stopped after moving_s.
void go_then_stop(Rig& rig, double q1_deg, double moving_s) {
  rig.run_s(0.3);
  rig.send(sim::CommandKind::go_to, q1_deg, 0.0);
  rig.run_s(moving_s);
  rig.send(sim::CommandKind::stop);
}

TEST(FirmwareSil, StopBrakesShortOfTheTargetWithoutReversing) {
  Rig rig;
  go_then_stop(rig, 20.0, 1.0);
  rig.run_until_idle(10.0);
  const double stopped_deg = rig.world().truth().q_deg[0];
  EXPECT_GT(stopped_deg, 3.0);
  EXPECT_LT(stopped_deg, 19.0);
  EXPECT_LT(rig.max_q_deg(0), stopped_deg + 0.02);
  rig.run_s(1.0);
  EXPECT_NEAR(rig.world().truth().q_deg[0], stopped_deg, 0.03);  // braked, within the deadband
}

// A go-to whose first leg is where a braking joint already is (an
// alignment's stopped sweep sent to its fit) must still let it come to rest
// before the relay leaves it: a joint disconnected at 0.05 deg/s coasts on
// for about 0.13 deg (time constant 2.6 s).
TEST(FirmwareSil, AGotoBesideABrakingJointLetsItSettleBeforeTheRelayLeavesIt) {
  Rig rig;
  go_then_stop(rig, 2.0, 0.4);
  const auto& q1 = rig.host().firmware().servo(hal::Axis::q1);
  while (rig.world().time_s() < 10.0 && !(q1.wants_drive() && std::abs(rig.world().truth().rate_dps[0]) < 0.05)) {
    rig.run_s(0.001);
  }
  ASSERT_TRUE(q1.wants_drive());  // still braking, nearly stopped
  rig.send(sim::CommandKind::go_to, rig.world().truth().q_deg[0], 0.5);
  while (rig.world().time_s() < 20.0 && rig.world().truth().relay_contact != hal::RelayContact::vertical) rig.run_s(0.001);
  ASSERT_EQ(rig.world().truth().relay_contact, hal::RelayContact::vertical);
  const double left_at_deg = rig.world().truth().q_deg[0];
  rig.run_s(5.0);
  EXPECT_NEAR(rig.world().truth().q_deg[0], left_at_deg, 0.003);  // at rest when the relay left it
  EXPECT_NEAR(rig.world().truth().q_deg[1], 0.5, 0.02);
}

TEST(FirmwareSil, JogMovesRelativeAndSetGainsIsAccepted) {
  Rig rig;
  rig.run_s(0.3);
  rig.send(sim::CommandKind::set_gains, 40.0, 0.2, 1);
  rig.send(sim::CommandKind::jog, -1.5, 0.0, 1);
  rig.run_until_idle(10.0);
  rig.send(sim::CommandKind::jog, -1.0, 0.0, 1);
  rig.run_until_idle(20.0);
  ASSERT_EQ(rig.acks().size(), 3u);
  for (const Ack& ack : rig.acks()) EXPECT_TRUE(ack.accepted) << ack.reason;
  EXPECT_NEAR(rig.world().truth().q_deg[1], -2.5, 0.02);
  EXPECT_NEAR(rig.world().truth().q_deg[0], 0.0, 1e-9);
  EXPECT_EQ(rig.world().truth().relay_transfers, 1);
}

TEST(FirmwareSil, WorksAcrossTheTickCounterWrap) {
  Rig rig(0xFFFFFFFFu - 700);  // wraps 0.7 s into the run, during the move
  rig.run_s(0.3);
  rig.send(sim::CommandKind::go_to, 2.0, -2.0);
  rig.run_until_idle(20.0);
  EXPECT_LT(rig.world().time_s(), 6.0);
  EXPECT_NEAR(rig.world().truth().q_deg[0], 2.0, 0.02);
  EXPECT_NEAR(rig.world().truth().q_deg[1], -2.0, 0.02);
  EXPECT_EQ(rig.world().truth().hot_switches, 0);
}

// Start-up, moves of every size on both axes (the servo bench's), combined
// moves with relay transfers, jogs and a stop: no fault rule may fire.
TEST(FirmwareSil, NormalOperationRaisesNoFault) {
  Rig rig;
  rig.run_s(0.3);
  const double targets[][2] = {{0.1, 0.0}, {1.0, 0.0}, {10.0, 0.0}, {40.0, 0.0}, {40.0, 0.5},
                               {-20.0, -10.0}, {0.0, 30.0}, {0.0, -0.05}, {0.0, 0.0}};
  for (const auto& t : targets) {
    rig.send(sim::CommandKind::go_to, t[0], t[1]);
    rig.run_until_idle(rig.world().time_s() + 30.0);
    EXPECT_NEAR(rig.world().truth().q_deg[0], t[0], 0.02);
    EXPECT_NEAR(rig.world().truth().q_deg[1], t[1], 0.02);
  }
  for (const int axis : {0, 1}) {
    for (const double move : {0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 45.0}) {  // aa-bench servo's moves, -m/2 to +m/2
      for (const double q : {-move / 2, move / 2}) {
        rig.send(sim::CommandKind::go_to, axis == 0 ? q : 0.0, axis == 1 ? q : 0.0);
        rig.run_until_idle(rig.world().time_s() + 30.0);
        EXPECT_NEAR(rig.world().truth().q_deg[axis], q, 0.02);
      }
    }
  }
  rig.send(sim::CommandKind::jog, 0.01, 0.0, 1);
  rig.run_until_idle(rig.world().time_s() + 10.0);
  rig.send(sim::CommandKind::go_to, -30.0, 5.0);
  rig.run_s(1.0);
  rig.send(sim::CommandKind::stop);
  rig.run_until_idle(rig.world().time_s() + 10.0);
  const fw::FaultMonitor& faults = rig.host().firmware().faults();
  for (std::size_t k = 0; k < fw::kFaultKinds; ++k) {
    EXPECT_EQ(faults.record(static_cast<fw::FaultKind>(k)).raised, 0u) << fw::fault_name(static_cast<fw::FaultKind>(k));
  }
  EXPECT_GE(rig.world().truth().relay_transfers, 3);
  for (const Ack& ack : rig.acks()) EXPECT_TRUE(ack.accepted) << ack.reason;
}

// A transient fault during an operator's GOTO: afterwards the mount stays in
// manual where the fault stopped it (1 deg off the beam: the alarm would have
// started a peak in monitor).
TEST(FirmwareSil, ATransientFaultKeepsTheOperatorsManualMode) {
  Rig rig(0, "[[event]]\nt_s = 0.8\nkind = \"fault\"\nfault = \"overrun\"\nmode = \"slow\"\nduration_s = 0.2\n");
  rig.run_s(0.3);
  rig.send(sim::CommandKind::go_to, 1.0, 0.0);
  rig.run_s(0.6);
  const fw::Firmware& fw = rig.host().firmware();
  ASSERT_TRUE(fw.faults().is_active(fw::FaultKind::overrun));
  EXPECT_EQ(fw.alignment().mode(), fw::AlignMode::fault);
  rig.run_s(1.5);  // cleared 1 s after the last overrun at 1.0 s
  EXPECT_EQ(fw.faults().active(), 0u);
  const double stopped_deg = rig.world().truth().q_deg[0];
  rig.run_s(6.0);
  EXPECT_EQ(fw.alignment().mode(), fw::AlignMode::manual);
  EXPECT_NEAR(rig.world().truth().q_deg[0], stopped_deg, 1e-6);
}

TEST(FirmwareSil, AJamIsLatchedBrakedAndClearedOnlyByClearFault) {
  Rig rig(0, "[[event]]\nt_s = 0.8\nkind = \"fault\"\nfault = \"stall\"\naxis = \"az\"\nduration_s = 3.0\n");
  rig.run_s(0.3);
  rig.send(sim::CommandKind::go_to, 10.0, 0.0);
  rig.run_s(0.5 + 0.4);  // the jam at 0.8 s, then the bound (two 200 ms windows)
  const fw::Firmware& fw = rig.host().firmware();
  ASSERT_TRUE(fw.faults().is_active(fw::FaultKind::stall));
  EXPECT_EQ(fw.faults().record(fw::FaultKind::stall).axis, 0);
  rig.run_s(0.01);
  EXPECT_EQ(fw.drive().mode, hal::DriveMode::brake);
  EXPECT_TRUE(rig.world().truth().brake_engaged);
  EXPECT_EQ(fw.alignment().mode(), fw::AlignMode::fault);
  rig.send(sim::CommandKind::go_to, 0.0, 0.0);
  rig.run_s(3.0);  // latched: still there after the jam is gone at 3.8 s
  EXPECT_TRUE(fw.faults().is_active(fw::FaultKind::stall));
  rig.send(sim::CommandKind::clear_fault);
  rig.send(sim::CommandKind::go_to, 0.0, 0.0);
  rig.run_until_idle(rig.world().time_s() + 20.0);
  ASSERT_EQ(rig.acks().size(), 4u);
  EXPECT_TRUE(rig.acks()[0].accepted);
  EXPECT_FALSE(rig.acks()[1].accepted);
  EXPECT_EQ(rig.acks()[1].reason, "motion fault active: CLEAR_FAULT (latched) or wait (transient)");
  EXPECT_TRUE(rig.acks()[2].accepted) << rig.acks()[2].reason;
  EXPECT_TRUE(rig.acks()[3].accepted) << rig.acks()[3].reason;
  EXPECT_EQ(fw.faults().active(), 0u);
  EXPECT_NEAR(rig.world().truth().q_deg[0], 0.0, 0.02);
  EXPECT_EQ(rig.world().truth().hard_stop_contacts, 0);
}

// Every kind of fault, back to service by itself: the part breaks while the
// mount is aligned, the mount slips 1.5 deg while it is broken, the part
// works again after 20 s; the operator's look sends CLEAR_FAULT 5 s later
// (refused for a transient fault, needed for a latched one). The supervisor
// must end on the main beam, in monitor, with no fault left.
struct FaultCase {
  const char* name;
  const char* toml;  // the fault's own keys
};

class FaultPathBack : public ::testing::TestWithParam<FaultCase> {};

TEST_P(FaultPathBack, EndsRealignedInMonitorWithNoFaultLeft) {
  const FaultCase c = GetParam();
  const std::string toml = std::string("[[event]]\nt_s = 20.0\nkind = \"fault\"\nduration_s = 20.0\n") + c.toml +
                           "\n[[event]]\nt_s = 20.5\nkind = \"slip\"\naz_deg = 1.2\nel_deg = 0.9\n";
  Rig rig(0, toml);
  rig.run_s(20.0);
  bool fault_seen = false;  // the firmware noticed (or was reset by) the broken part
  double worst_loss_db = 0.0;
  for (int i = 0; i < 2500; ++i) {  // the part works again at 40 s
    rig.run_s(0.01);
    fault_seen = fault_seen || rig.host().restarts() > 0 || rig.host().firmware().faults().active() != 0;
    worst_loss_db = std::max(worst_loss_db, sil::pointing_loss_db(rig.world()));
  }
  EXPECT_TRUE(fault_seen) << c.name;
  EXPECT_GT(worst_loss_db, 3.0) << c.name << ": the slip must take the mount off its peak";
  rig.send(sim::CommandKind::clear_fault);
  rig.run_s(180.0);
  const fw::Firmware& fw = rig.host().firmware();
  EXPECT_EQ(fw.faults().active(), 0u) << c.name;
  EXPECT_EQ(fw.alignment().mode(), fw::AlignMode::monitor) << c.name;
  EXPECT_LE(sil::pointing_loss_db(rig.world()), 1.0) << c.name;
  EXPECT_EQ(rig.world().truth().hard_stop_contacts, 0) << c.name;
}

INSTANTIATE_TEST_SUITE_P(
    EveryKind, FaultPathBack,
    ::testing::Values(FaultCase{"stall", "fault = \"stall\"\naxis = \"az\""},
                      FaultCase{"encoder_frozen", "fault = \"encoder\"\naxis = \"el\"\nmode = \"frozen\""},
                      FaultCase{"limit_switch", "fault = \"limit_switch\"\naxis = \"az\""},
                      FaultCase{"relay_welded", "fault = \"relay\"\nmode = \"welded\""},
                      FaultCase{"relay_open", "fault = \"relay\"\nmode = \"open\""},
                      FaultCase{"rsl_stuck", "fault = \"rsl_sensor\"\nmode = \"stuck\""},
                      FaultCase{"rsl_silent", "fault = \"rsl_sensor\"\nmode = \"silent\""},
                      FaultCase{"brownout", "fault = \"brownout\""},
                      FaultCase{"overrun_slow", "fault = \"overrun\"\nmode = \"slow\""}),
    [](const auto& info) { return std::string(info.param.name); });

// Both 32-bit counters, the 1 kHz tick and the cycle counter, started just
// before the wrap: a scenario ends exactly as the same run from zero (the
// plant and the firmware are deterministic; only the counters differ).
// 1 ms of host time before the cycle counter wraps: among the first few
// hundred ticks (scheduler_test wraps it inside a task deterministically).
constexpr uint32_t kCyclesBeforeWrap = 1'000'000;

// acks, alignments: what the run from zero must do, so the comparison is not vacuous.
void expect_same_run(const std::string& toml, double duration_s, uint32_t ticks_before_wrap, std::size_t acks,
                     uint32_t alignments) {
  Rig from_zero(0, toml);
  Rig wrapped(0u - ticks_before_wrap, toml, 0u - kCyclesBeforeWrap);
  from_zero.run_s(duration_s);
  wrapped.run_s(duration_s);
  const sim::PlantTruth& a = wrapped.world().truth();
  const sim::PlantTruth& b = from_zero.world().truth();
  constexpr double kEncoderDeg = 360.0 / 65536 * 50 / 200;  // one count of the finer (horizontal) axis
  EXPECT_NEAR(a.q_deg[0], b.q_deg[0], kEncoderDeg);
  EXPECT_NEAR(a.q_deg[1], b.q_deg[1], kEncoderDeg);
  EXPECT_EQ(a.relay_transfers, b.relay_transfers);
  EXPECT_EQ(a.hot_switches, 0);
  EXPECT_EQ(a.hard_stop_contacts, 0);
  EXPECT_EQ(wrapped.acks(), from_zero.acks());
  const fw::Firmware& fa = wrapped.host().firmware();
  const fw::Firmware& fb = from_zero.host().firmware();
  ASSERT_EQ(from_zero.acks().size(), acks);
  ASSERT_EQ(fb.alignment().status().alignments, alignments);
  EXPECT_EQ(fa.faults().active(), 0u);
  EXPECT_EQ(fa.alignment().status().mode, fb.alignment().status().mode);
  EXPECT_EQ(fa.alignment().status().alignments, fb.alignment().status().alignments);
  for (std::size_t i = 0; i < fw::Firmware::kTaskCount; ++i) {
    EXPECT_EQ(fa.scheduler().stats()[i].runs, fb.scheduler().stats()[i].runs) << i;
  }
  // A difference taken the wrong way across the wrap reads about 2^32 ns = 4.3 s.
  EXPECT_LT(fa.scheduler().max_tick_us(), 1'000'000u);
}

TEST(FirmwareSil, GotoThroughBothCounterWrapsEndsAsFromZero) {
  // goto_combined.toml: the tick counter wraps 2 s in, during the horizontal
  // leg, before the relay switch; two rejections at 6 and 6.5 s.
  expect_same_run(
      "[[command]]\nt_s = 0.5\nkind = \"goto\"\nq1_deg = 5.0\nq2_deg = 3.0\n"
      "[[command]]\nt_s = 6.0\nkind = \"goto\"\nq1_deg = 50.0\nq2_deg = 3.0\n"
      "[[command]]\nt_s = 6.5\nkind = \"jog\"\naxis = \"el\"\ndelta_deg = 60.0\n",
      8.0, 2000, 3, 0);
}

TEST(FirmwareSil, AlignmentAfterASlipThroughBothCounterWrapsEndsAsFromZero) {
  // The default scenario to 30 s: the slip at 10 s, the search from about
  // 12 s; the tick counter wraps at 12 s, in the middle of it.
  expect_same_run(sim::default_scenario_toml(), 30.0, 12000, 0, 1);
}

}  // namespace
}  // namespace aa::sil
