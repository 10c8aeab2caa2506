// FaultMonitor on hand-made inputs: every rule is fed what the servo tick or
// the RSL task would see, once with the fault (detected within its bound) and
// once with the nearest normal operation (never detected).
#include "aa/fw/fault_monitor.hpp"
#include "aa/ground/reason_text.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "aa/fw/config.hpp"
#include "aa/hal/limit_switches.hpp"

namespace aa::fw {
namespace {

using hal::Axis;

constexpr uint32_t kJump = 50;  // counts per tick, both axes
constexpr int32_t kSoftMdeg = 44000;

class Rig {
 public:
  explicit Rig(int32_t start_counts = 0, const FaultMonitor::Config& config = {}) {
    const FaultMonitor::AxisLimits limits[hal::kAxisCount] = {{kJump, kSoftMdeg}, {kJump, kSoftMdeg}};
    EXPECT_EQ(monitor.configure(config, limits), hal::Status::ok);
    sense.axis[0] = {true, start_counts, 0};
    sense.axis[1] = {true, start_counts, 0};
    tick();  // the first reading: from here on there are steps to judge
  }
  // One servo tick: the driven axis moves by step counts under drive_mv.
  void tick(int32_t step = 0, int32_t drive_mv = 0) {
    // Modulo 2^32, as the hardware counter wraps (unsigned: no signed overflow).
    int32_t& counts = sense.axis[hal::index(sense.driven_axis)].counts;
    counts = static_cast<int32_t>(static_cast<uint32_t>(counts) + static_cast<uint32_t>(step));
    sense.drive_mv = drive_mv;
    monitor.update(sense, now++);
    FaultMonitor::Event e{};
    while (monitor.pop_event(e)) events.push_back(e);
  }
  // Ticks until the kind is raised or n ticks passed; returns the ticks taken (n + 1: never).
  uint32_t ticks_until(FaultKind kind, uint32_t n, int32_t step, int32_t drive_mv) {
    for (uint32_t i = 1; i <= n; ++i) {
      tick(step, drive_mv);
      if (monitor.is_active(kind)) return i;
    }
    return n + 1;
  }
  // clipped: what RslMonitor::clipped() says of the sample (rsl_monitor_test).
  void rsl(uint16_t code, uint32_t seq, RslStatus status = RslStatus::ok, uint32_t ticks = 10, bool clipped = false) {
    monitor.update_rsl({code, seq}, hal::Status::ok, status, clipped, now);
    for (uint32_t i = 0; i < ticks; ++i) tick();
  }

  FaultMonitor monitor;
  MotionSense sense;
  uint32_t now = 1000;
  std::vector<FaultMonitor::Event> events;
};

// ---- stall ---------------------------------------------------------------------------

TEST(FaultMonitor, StallIsRaisedWithinTwoWindowsOfDriveWithoutCounts) {
  Rig rig;
  for (const Axis axis : {Axis::q1, Axis::q2}) {
    Rig r;
    r.sense.driven_axis = axis;
    EXPECT_LE(r.ticks_until(FaultKind::stall, 400, 0, 7200), 200u);
    EXPECT_EQ(r.monitor.record(FaultKind::stall).axis, static_cast<int8_t>(axis));
    EXPECT_TRUE(r.monitor.blocks_motion());
    EXPECT_FALSE(r.monitor.allows_drive(axis, 1));
  }
  // Jammed after a window that moved: the next window catches it.
  rig.ticks_until(FaultKind::stall, 150, 1, 7200);
  EXPECT_FALSE(rig.monitor.is_active(FaultKind::stall));
  EXPECT_LE(rig.ticks_until(FaultKind::stall, 400, 0, -7200), 250u);
}

TEST(FaultMonitor, NoStallWhileTheAxisMovesOrTheDriveIsLow) {
  Rig moving;
  // 20 counts per 200 ms window (0.1 count per tick) is the least that passes on q1.
  for (int i = 0; i < 4000; ++i) moving.tick(i % 10 == 0 ? 1 : 0, 7200);
  EXPECT_EQ(moving.monitor.active(), 0u);
  Rig low;
  EXPECT_EQ(low.ticks_until(FaultKind::stall, 4000, 0, 2999), 4001u);  // below stall_drive_mv
  Rig other;
  other.sense.driven_axis = Axis::q2;
  other.sense.axis[1].counts = 0;
  // q1 still while the drive is on q2 (and q2 moving): the disconnected axis never stalls.
  EXPECT_EQ(other.ticks_until(FaultKind::stall, 4000, 1, 7200), 4001u);
}

TEST(FaultMonitor, ReversingUnderDriveIsNoStall) {
  Rig rig;
  // Decelerate from 20 counts/tick to 0 and back the other way under full reverse drive.
  int32_t rate = 20;
  for (int i = 0; i < 600; ++i) {
    rig.tick(rate, -7200);
    if (i % 15 == 0) --rate;
  }
  EXPECT_EQ(rig.monitor.active(), 0u);
}

// ---- encoder -------------------------------------------------------------------------

TEST(FaultMonitor, EncoderJumpIsRaisedInTheTickItHappens) {
  Rig rig;
  rig.tick(static_cast<int32_t>(kJump), 0);
  rig.tick(-static_cast<int32_t>(kJump), 0);
  EXPECT_FALSE(rig.monitor.is_active(FaultKind::encoder));  // at the limit: possible
  rig.sense.axis[1].counts += static_cast<int32_t>(kJump) + 1;  // the disconnected axis too
  rig.tick();
  ASSERT_TRUE(rig.monitor.is_active(FaultKind::encoder));
  EXPECT_EQ(rig.monitor.record(FaultKind::encoder).detail, FaultDetail::encoder_jump);
  EXPECT_EQ(rig.monitor.record(FaultKind::encoder).axis, 1);
}

TEST(FaultMonitor, JumpAcrossTheCounterWrapIsAStepNotAJump) {
  Rig rig(INT32_MAX - 5);
  rig.tick(10, 0);  // wraps to INT32_MIN + 4: a step of 10 counts
  EXPECT_EQ(rig.monitor.active(), 0u);
}

TEST(FaultMonitor, CountsRunningAgainstTheDriveAndSpeedingUpAreAnEncoderFault) {
  Rig rig;
  // Reversed encoder: the drive pushes +, the counts say -, faster every tick.
  uint32_t ticks = 0;
  for (int32_t i = 0; i < 300 && !rig.monitor.is_active(FaultKind::encoder); ++i, ++ticks) {
    rig.tick(-(i / 10), 7200);
  }
  EXPECT_LE(ticks, 200u);
  EXPECT_EQ(rig.monitor.record(FaultKind::encoder).detail, FaultDetail::encoder_direction);
}

TEST(FaultMonitor, BrakingAgainstTheMotionIsNoEncoderFault) {
  Rig rig;
  // Moving - and braking with + drive: against the drive but slowing down.
  for (int32_t i = 0; i < 400; ++i) rig.tick(-std::max(0, 20 - i / 20), 7200);
  EXPECT_EQ(rig.monitor.active(), 0u);
}

TEST(FaultMonitor, FailedEncoderReadsAreAFaultAfterTheToleratedRun) {
  Rig rig;
  rig.sense.axis[0].counts_ok = false;
  for (int i = 0; i < 5; ++i) rig.tick();
  EXPECT_FALSE(rig.monitor.is_active(FaultKind::encoder));
  rig.tick();
  ASSERT_TRUE(rig.monitor.is_active(FaultKind::encoder));
  EXPECT_EQ(rig.monitor.record(FaultKind::encoder).detail, FaultDetail::encoder_read);
  EXPECT_STREQ(reason_text(rig.monitor.clear(hal::RelayContact::horizontal, rig.now)), "encoder reads still failing");
  rig.sense.axis[0].counts_ok = true;
  rig.tick();
  EXPECT_EQ(rig.monitor.clear(hal::RelayContact::horizontal, rig.now), AckReason::none);
  EXPECT_EQ(rig.monitor.active(), 0u);
}

// ---- limits --------------------------------------------------------------------------

TEST(FaultMonitor, LimitSwitchAllowsOnlyMotionAwayAndClearsAfterTheHold) {
  Rig rig;
  rig.sense.limits_pressed = hal::kLimitQ1High;
  rig.tick();
  ASSERT_TRUE(rig.monitor.is_active(FaultKind::limit));  // the same tick
  EXPECT_EQ(rig.monitor.limit_side(Axis::q1), 1);
  EXPECT_FALSE(rig.monitor.allows_drive(Axis::q1, 1));
  EXPECT_TRUE(rig.monitor.allows_drive(Axis::q1, -1));
  EXPECT_TRUE(rig.monitor.allows_drive(Axis::q2, 1));
  EXPECT_FALSE(rig.monitor.blocks_motion());
  EXPECT_STREQ(reason_text(rig.monitor.clear(hal::RelayContact::horizontal, rig.now)),
               "no latched fault to clear (transient faults clear themselves)");
  rig.sense.limits_pressed = 0;
  for (int i = 0; i < 999; ++i) rig.tick();
  EXPECT_TRUE(rig.monitor.is_active(FaultKind::limit));
  rig.tick();
  EXPECT_FALSE(rig.monitor.is_active(FaultKind::limit));
  EXPECT_EQ(rig.monitor.limit_side(Axis::q1), 0);
  ASSERT_EQ(rig.events.size(), 2u);
  EXPECT_TRUE(rig.events[0].raised);
  EXPECT_FALSE(rig.events[1].raised);
}

TEST(FaultMonitor, BeyondTheSoftLimitByTheOvertravelIsALimitFault) {
  Rig rig;
  rig.sense.axis[1].angle_mdeg = -(kSoftMdeg + 500);
  rig.tick();
  EXPECT_EQ(rig.monitor.active(), 0u);
  rig.sense.axis[1].angle_mdeg = -(kSoftMdeg + 501);
  rig.tick();
  ASSERT_TRUE(rig.monitor.is_active(FaultKind::limit));
  EXPECT_EQ(rig.monitor.limit_side(Axis::q2), -1);
  EXPECT_EQ(rig.monitor.record(FaultKind::limit).detail, FaultDetail::limit_soft);
}

// ---- relay ---------------------------------------------------------------------------

TEST(FaultMonitor, RelayFaultIsLatchedAndClearsOnlyWithTheContactAtRest) {
  Rig rig;
  rig.sense.relay_fault = RelaySwitch::Fault::contact_welded;
  rig.tick();
  ASSERT_TRUE(rig.monitor.is_active(FaultKind::relay));
  EXPECT_EQ(rig.monitor.record(FaultKind::relay).detail, FaultDetail::relay_welded);
  rig.sense.relay_fault = RelaySwitch::Fault::none;
  for (int i = 0; i < 5000; ++i) rig.tick();
  EXPECT_TRUE(rig.monitor.is_active(FaultKind::relay));  // latched
  EXPECT_STREQ(reason_text(rig.monitor.clear(hal::RelayContact::vertical, rig.now)), "relay contact still disagrees with the coil");
  EXPECT_STREQ(reason_text(rig.monitor.clear(hal::RelayContact::open, rig.now)), "relay contact still disagrees with the coil");
  EXPECT_EQ(rig.monitor.clear(hal::RelayContact::horizontal, rig.now), AckReason::none);
  EXPECT_EQ(rig.monitor.active(), 0u);
  EXPECT_EQ(rig.monitor.record(FaultKind::relay).raised, 1u);
}

// ---- RSL sensor ----------------------------------------------------------------------

TEST(FaultMonitor, RslStatusNotOkForTheBoundIsASensorFault) {
  for (const RslStatus status : {RslStatus::stale, RslStatus::rail_low, RslStatus::read_error}) {
    Rig rig;
    uint32_t seq = 1;
    rig.rsl(static_cast<uint16_t>(2000 + seq), seq);
    const uint32_t start = rig.now;
    while (!rig.monitor.is_active(FaultKind::rsl_sensor) && rig.now - start < 2000) rig.rsl(2000, ++seq, status);
    EXPECT_GE(rig.now - start, 500u);
    EXPECT_LE(rig.now - start, 510u);
    EXPECT_NE(rig.monitor.record(FaultKind::rsl_sensor).detail, FaultDetail::none);
  }
}

TEST(FaultMonitor, OneCodeForTheStuckTimeIsASensorFaultAndMovingCodesAreNot) {
  Rig noisy;
  for (uint32_t seq = 1; seq < 1000; ++seq) noisy.rsl(static_cast<uint16_t>(2000 + (seq * 7) % 5), seq);
  EXPECT_EQ(noisy.monitor.active(), 0u);
  Rig stuck;
  uint32_t seq = 1;
  const uint32_t start = stuck.now;
  while (!stuck.monitor.is_active(FaultKind::rsl_sensor) && stuck.now - start < 3000) stuck.rsl(2000, seq++);
  EXPECT_GE(stuck.now - start, 1000u);
  EXPECT_LE(stuck.now - start, 1010u);
  EXPECT_EQ(stuck.monitor.record(FaultKind::rsl_sensor).detail, FaultDetail::rsl_stuck);
  EXPECT_FALSE(stuck.monitor.blocks_motion());  // an RSL fault stops the alignment only
  // Moving again: cleared after the hold.
  for (int i = 0; i < 99; ++i) stuck.rsl(static_cast<uint16_t>(2001 + i % 2), seq++);
  EXPECT_TRUE(stuck.monitor.is_active(FaultKind::rsl_sensor));
  for (int i = 0; i < 2; ++i) stuck.rsl(static_cast<uint16_t>(2001 + i % 2), seq++);
  EXPECT_FALSE(stuck.monitor.is_active(FaultKind::rsl_sensor));
}

TEST(FaultMonitor, AReadingClippedAtTheOdusRangeOrANoiseFreeOneIsNotStuck) {
  Rig floor;
  // -100.00 dBm, the ODU's lowest reading: code 410 reads -99.99 dBm.
  for (uint32_t seq = 1; seq < 500; ++seq) floor.rsl(410, seq, RslStatus::ok, 10, true);
  EXPECT_EQ(floor.monitor.active(), 0u);
  Rig unclipped;  // the same code held away from the ends: stuck
  for (uint32_t seq = 1; seq < 500; ++seq) unclipped.rsl(410, seq);
  EXPECT_TRUE(unclipped.monitor.is_active(FaultKind::rsl_sensor));
  FaultMonitor::Config off;
  off.rsl_stuck_ms = 0;
  Rig quiet(0, off);
  for (uint32_t seq = 1; seq < 500; ++seq) quiet.rsl(2000, seq);
  EXPECT_EQ(quiet.monitor.active(), 0u);
}

// ---- timing, resets ------------------------------------------------------------------

TEST(FaultMonitor, OverrunNeedsConsecutiveTicksOverTheSlot) {
  Rig rig;
  for (int i = 0; i < 100; ++i) {
    rig.sense.last_tick_us = i % 3 == 2 ? 100u : 5000u;  // two over, one within: a preempted host
    rig.tick();
  }
  EXPECT_EQ(rig.monitor.active(), 0u);
  rig.sense.last_tick_us = 1001;
  for (int i = 0; i < 3; ++i) rig.tick();
  ASSERT_TRUE(rig.monitor.is_active(FaultKind::overrun));
  EXPECT_TRUE(rig.monitor.blocks_motion());
  rig.sense.last_tick_us = 1000;  // at the slot: not over
  for (int i = 0; i < 500; ++i) rig.tick();
  rig.sense.last_tick_us = 5000;  // one preempted tick does not hold the fault
  rig.tick();
  rig.sense.last_tick_us = 1000;
  for (int i = 0; i < 498; ++i) rig.tick();
  EXPECT_TRUE(rig.monitor.is_active(FaultKind::overrun));
  rig.tick();  // 1000 ticks after the run ended
  EXPECT_FALSE(rig.monitor.is_active(FaultKind::overrun));
}

TEST(FaultMonitor, BrownoutAndWatchdogResetsHoldTheMountForTheBootHold) {
  for (const auto cause : {hal::ResetCause::brownout, hal::ResetCause::watchdog}) {
    Rig rig;
    rig.monitor.boot(cause, rig.now);
    const FaultKind kind = cause == hal::ResetCause::brownout ? FaultKind::brownout : FaultKind::watchdog;
    EXPECT_TRUE(rig.monitor.is_active(kind));
    EXPECT_TRUE(rig.monitor.blocks_motion());
    for (int i = 0; i < 499; ++i) rig.tick();
    EXPECT_TRUE(rig.monitor.is_active(kind));
    rig.tick();
    EXPECT_EQ(rig.monitor.active(), 0u);
  }
  Rig power_on;
  power_on.monitor.boot(hal::ResetCause::power_on, 0);
  EXPECT_EQ(power_on.monitor.active(), 0u);
}

TEST(FaultMonitor, NonsenseConfigIsRefused) {
  FaultMonitor m;
  FaultMonitor::Config c;
  c.overrun_ticks = 0;
  const FaultMonitor::AxisLimits ok[hal::kAxisCount] = {{kJump, kSoftMdeg}, {kJump, kSoftMdeg}};
  EXPECT_EQ(m.configure(c, ok), hal::Status::out_of_range);
  const FaultMonitor::AxisLimits no_jump[hal::kAxisCount] = {{0, kSoftMdeg}, {kJump, kSoftMdeg}};
  EXPECT_EQ(m.configure(FaultMonitor::Config{}, no_jump), hal::Status::out_of_range);
  EXPECT_EQ(m.configure(FaultMonitor::Config{}, ok), hal::Status::ok);
  EXPECT_EQ(m.configure(FaultMonitor::Config{}, ok), hal::Status::out_of_range);  // once
}

TEST(FaultMonitor, JumpThresholdIsTwiceTheTopSpeedOfTheModel) {
  const FirmwareConfig c = default_firmware_config();
  // Horizontal: b u / a = 2.085 x 7.2 / 0.46819 = 32.06 deg/s at 728.2 counts/deg: 23.35 counts/tick.
  const FaultMonitor::AxisLimits h = fault_limits_for(c.servo[0], c.supply_v, 1000);
  EXPECT_EQ(h.jump_counts_per_tick, 2u * 24u + 2u);
  EXPECT_EQ(h.soft_limit_mdeg, 44000);
  // Vertical: 1.4748 x 7.2 / 1.29782 = 8.18 deg/s at 127.4 counts/deg: 1.04 counts/tick.
  const FaultMonitor::AxisLimits v = fault_limits_for(c.servo[1], c.supply_v, 1000);
  EXPECT_EQ(v.jump_counts_per_tick, 2u * 2u + 2u);
}

}  // namespace
}  // namespace aa::fw
