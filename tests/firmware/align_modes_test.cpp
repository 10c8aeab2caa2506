// The alignment supervisor's parts one at a time: the sweep and the dwell it
// is made of, and each mode class driven alone against a recording
// ModeSwitch, on a noiseless parabolic beam (the whole supervisor is
// alignment_test.cpp's).
#include "aa/fw/align_modes.hpp"
#include "aa/ground/reason_text.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "align_fakes.hpp"

namespace aa::fw {
namespace {

constexpr double kHpbwDeg = 1.888;
constexpr double kExpectedDbm = -33.5;
constexpr double kFloorDbm = -75.0;  // off the main beam: sidelobes and scatter, flat to the probes

// A dish's level off its beam as the search sees it: rings of sidelobes
// (spaced 0.8 HPBW, nulls between them) under an envelope falling 50 dB a
// decade, on a flat background.
double ring_pattern_dbm(double off_axis_deg) {
  const double r = std::max(off_axis_deg / kHpbwDeg, 1e-3);
  if (r < 1.0) return kExpectedDbm - 12.0 * r * r;
  const double ring = std::pow(std::cos(std::numbers::pi * (r - 1.0) / 0.8), 2.0);
  const double lobe_dbm = kExpectedDbm - 14.0 - 50.0 * std::log10(r) + 10.0 * std::log10(std::max(ring, 1e-6));
  return std::max(lobe_dbm, kFloorDbm);
}

// Three verdicts on a peak, for conclude_on_peak (any codes would do).
constexpr AlignReason kReference = AlignReason::slope_on_peak_reference;
constexpr AlignReason kFade = AlignReason::slope_fade;
constexpr AlignReason kBeyond = AlignReason::slope_beyond;

// The transitions a mode asked for, as "to(detail): reason" (the code's text).
class RecordingSwitch final : public ModeSwitch {
 public:
  void to_monitor(AlignReason reason) override { record("monitor", reason); }
  void to_verify(VerifyFor why, AlignReason reason) override {
    record(why == VerifyFor::slow_drop ? "verify(slow)" : why == VerifyFor::deep_drop ? "verify(deep)" : "verify(peak_end)",
           reason);
  }
  void to_peak(AlignReason reason) override { record("peak", reason); }
  void to_acquire(bool resume, AlignReason reason) override { record(resume ? "acquire(resume)" : "acquire", reason); }
  void to_parked(AlignReason reason) override { record("parked", reason); }

  std::vector<std::string> to;
  std::vector<std::string> reasons;

 private:
  void record(const char* mode, AlignReason reason) {
    to.emplace_back(mode);
    reasons.emplace_back(reason_text(reason));
  }
};

// One mode on its own: the context it shares, a fake motion layer, and a
// beam whose peak sits at peak_mdeg.
class ModeRig {
 public:
  ModeRig() : nv_store(nv), ctx(motion, rsl, nv_store) {
    EXPECT_EQ(rsl.configure(fake_rsl_config(kExpectedDbm, 300, 100)), hal::Status::ok);
    config.rsl_lag_ms = 0;  // the fake beam has no AGC lag
    config.retry_after_s = 5;
    ctx.configure(config);
  }

  double rsl_dbm() const {
    const double d1 = (motion.q[0] - peak_mdeg[0]) / 1000.0;
    const double d2 = (motion.q[1] - peak_mdeg[1]) / 1000.0;
    const double floor_dbm = kFloorDbm + floor_tilt_db_per_deg * motion.q[0] / 1000.0;
    const double beam_dbm = rings ? ring_pattern_dbm(std::hypot(d1, d2)) : kExpectedDbm - 12.0 * (d1 * d1 + d2 * d2) / (kHpbwDeg * kHpbwDeg);
    const double level_dbm = std::max(beam_dbm, floor_dbm) - fade_db;
    return std::max(level_dbm, detector_floor_dbm);
  }

  // One 10 ms tick, as the supervisor runs it: the joints move, a reading
  // arrives, the context records, the mode sees the reading, then updates.
  void tick(SupervisorMode& mode) {
    motion.step();
    feed_rsl(rsl, rsl_dbm(), ++seq);
    ctx.tick();
    RslReading reading;
    while (rsl.pop_reading(reading)) mode.on_sample(ctx.sample(reading));
    mode.update();
  }

  // Ticks until the mode asks for a transition (true) or seconds pass.
  bool run_until_transition(SupervisorMode& mode, double seconds) {
    const std::size_t before = next.to.size();
    for (int i = 0; i < static_cast<int>(seconds * 100); ++i) {
      tick(mode);
      if (next.to.size() > before) return true;
    }
    return false;
  }

  // As run_until_transition(), and the lowest level the mount read on the way.
  bool run_watching_lowest(SupervisorMode& mode, double seconds, double& lowest_dbm) {
    lowest_dbm = rsl_dbm();
    for (int i = 0; i < static_cast<int>(seconds * 100); ++i) {
      const bool moved_on = run_until_transition(mode, 0.01);
      lowest_dbm = std::min(lowest_dbm, rsl_dbm());
      if (moved_on) return true;
    }
    return false;
  }

  // As run_until_transition(), and the farthest q1 went from 0 on the way.
  bool run_watching_farthest_q1(SupervisorMode& mode, double seconds, double& farthest_mdeg) {
    farthest_mdeg = 0.0;
    const std::size_t before = next.to.size();
    for (int i = 0; i < static_cast<int>(seconds * 100) && next.to.size() == before; ++i) {
      tick(mode);
      farthest_mdeg = std::max(farthest_mdeg, std::abs(motion.q[0]));
    }
    return next.to.size() > before;
  }

  // Only the context and the RSL monitor, no mode: the histories fill.
  void idle_s(double seconds) {
    for (int i = 0; i < static_cast<int>(seconds * 100); ++i) {
      motion.step();
      feed_rsl(rsl, rsl_dbm(), ++seq);
      ctx.tick();
      RslReading reading;
      while (rsl.pop_reading(reading)) ctx.sample(reading);
    }
  }

  double pointing_error_mdeg() const { return std::hypot(motion.q[0] - peak_mdeg[0], motion.q[1] - peak_mdeg[1]); }

  FakeMotion motion;
  hal_testing::FakeClock clock;
  hal_testing::FakeNvStorage nv{clock};
  NvPosition nv_store;
  RslMonitor rsl;
  AlignConfig config;
  AlignContext ctx;
  RecordingSwitch next;
  double peak_mdeg[2] = {0.0, 0.0};
  double fade_db = 0.0;
  double floor_tilt_db_per_deg = 0.0;  // a far sidelobe's slope across the floor
  bool rings = false;                  // the beam has sidelobes (ring_pattern_dbm), not only a main lobe
  double detector_floor_dbm = -200.0;  // the ODU reads no lower (-100 dBm: RslMonitor's floor_cdbm)
  uint32_t seq = 0;
};

// Exposes the verdict every mode shares, to test it without a whole peak.
class ConcludingMode final : public SupervisorMode {
 public:
  using SupervisorMode::SupervisorMode;
  AlignMode id() const override { return AlignMode::peak; }
  void update() override {}
  void conclude(int32_t level_cdbm, bool probed) { conclude_on_peak(level_cdbm, probed, kReference, kFade, kBeyond); }
};

// ---- Sweep ------------------------------------------------------------------

int32_t beam_cdbm(int32_t curvature, int32_t x_mdeg, int32_t peak_x_mdeg) {
  const int64_t d = x_mdeg - peak_x_mdeg;
  return static_cast<int32_t>(-3350 - int64_t{curvature} * d * d / 1000000);
}

TEST(Sweep, FitFindsThePeakAndDropsReadingsFarBelowTheBest) {
  const int32_t k = static_cast<int32_t>(1200.0e6 / (1888.0 * 1888.0));
  Sweep clean;
  Sweep with_null;
  clean.begin(k);
  with_null.begin(k);
  with_null.add(-3000, -6000);  // a reading towards a null: it would bend the fit
  for (int32_t x = -800; x <= 800; x += 20) {
    clean.add(x, beam_cdbm(k, x, 300));
    with_null.add(x, beam_cdbm(k, x, 300));
  }
  const PeakEstimate a = clean.estimate(450);
  const PeakEstimate b = with_null.estimate(450);
  ASSERT_TRUE(a.valid);
  EXPECT_NEAR(a.peak_mdeg, 300, 10);
  EXPECT_NEAR(a.peak_cdbm, -3350, 5);
  EXPECT_EQ(b.peak_mdeg, a.peak_mdeg);
  EXPECT_EQ(b.samples, a.samples);
  EXPECT_EQ(beam_cdbm(k, clean.best_x_mdeg(), 300), -3350);  // on the flat top (integer cdB)
}

TEST(Sweep, TrendTellsPastThePeakFromDownhill) {
  Sweep over_peak;
  over_peak.begin(336);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(over_peak.trend(-4000, 3), Sweep::Trend::undecided);  // catching up
  EXPECT_EQ(over_peak.trend(-3950, 3), Sweep::Trend::undecided);  // rising
  EXPECT_EQ(over_peak.trend(-3950 - Sweep::kFallCdb + 10, 3), Sweep::Trend::undecided);  // not fallen enough
  EXPECT_EQ(over_peak.trend(-3950 - Sweep::kFallCdb - 10, 3), Sweep::Trend::past_peak);

  Sweep downhill;
  downhill.begin(336);
  for (int i = 0; i < 3; ++i) downhill.trend(-4000, 3);
  EXPECT_EQ(downhill.trend(-4000 - Sweep::kFallCdb - 10, 3), Sweep::Trend::downhill);
}

TEST(Sweep, RateGivesEnoughReadingsOverTheSpan) {
  // 12 readings over 1.2 deg at 100 Hz allow 10 deg/s: the per-beamwidth rate binds.
  EXPECT_EQ(Sweep::rate_mdeg_s(1200, 100, 5000), 5000);
  // At 2 Hz: 2 x 1200 / 12 = 200 mdeg/s, whatever the sign of the span.
  EXPECT_EQ(Sweep::rate_mdeg_s(-1200, 2, 5000), 200);
  EXPECT_EQ(Sweep::rate_mdeg_s(0, 2, 5000), 1);  // never a zero rate
}

// ---- Dwell ------------------------------------------------------------------

// ---- LineProfile ----------------------------------------------------------

TEST(LineProfile, TheChordsMiddleIsTheClosestApproachWhateverTheRings) {
  // A row 2.5 deg from the beam, whose closest approach lies at x = 7.3 deg:
  // the rings make the level rise and fall across it, the chord's middle
  // is still where the row passes nearest.
  LineProfile p;
  p.begin(-32000, 32000);
  for (int32_t x = -32000; x <= 32000; x += 100) p.add(x, static_cast<int32_t>(std::lround(100 * ring_pattern_dbm(std::hypot((x - 7300) / 1000.0, 2.5)))));
  const LineProfile::Chord c = p.chord(static_cast<int32_t>((kFloorDbm + 3.0) * 100), 2 * 1888);
  ASSERT_TRUE(c.seen);
  EXPECT_TRUE(c.closed_low && c.closed_high);
  EXPECT_NEAR(c.mid_mdeg(), 7300, 500);  // a bin (0.5 deg)
  EXPECT_GT(c.high_mdeg - c.low_mdeg, 6000);  // the sidelobes, not just the main lobe's width
  EXPECT_EQ(p.lowest_cdbm(0), static_cast<int32_t>(kFloorDbm * 100));
  // The highest crest lies near the closest approach too, within sqrt(2 d s) (2.8 deg here).
  EXPECT_NEAR(p.highest_mdeg(0), 7300, 2800);
}

TEST(LineProfile, AnEdgeIsFoundOnlyOnceTheReadingsReachTheGapBeyondIt) {
  LineProfile p;
  p.begin(0, 12800);  // 100 mdeg bins
  for (int32_t x = 6000; x <= 9000; x += 50) p.add(x, x <= 7000 ? -5000 : -8000);
  LineProfile::Chord c = p.chord(-6000, 1500);
  ASSERT_TRUE(c.seen);
  EXPECT_EQ(c.low_mdeg, 6000);
  EXPECT_EQ(c.high_mdeg, 7100);
  EXPECT_FALSE(c.closed_low);  // nothing read below 6 deg yet
  EXPECT_TRUE(c.closed_high);  // read on to 9 deg, 1.9 deg past it
  c = p.chord(-6000, 2500);
  EXPECT_FALSE(c.closed_high);  // a dip narrower than the gap may be a null between rings
  EXPECT_FALSE(p.chord(-4000, 1500).seen);
}

TEST(Dwell, WaitsForTheMoveThenTheSettleThenAverages) {
  ModeRig rig;
  rig.idle_s(1.0);
  Dwell dwell;
  const int32_t target[2] = {300, 0};  // 10 ticks at 30 mdeg per tick
  rig.motion.move_to(target, 0);
  dwell.after_move();
  int32_t average = 0;
  int ticks = 0;
  while (!dwell.update(rig.motion, rig.rsl, 20, 8, average) && ticks < 1000) {
    rig.idle_s(0.01);
    ++ticks;
  }
  // About 10 ticks moving, 20 settling, 8 readings averaged.
  EXPECT_GE(ticks, 10 + 20 + 8 - 2);
  EXPECT_LE(ticks, 10 + 20 + 8 + 2);
  EXPECT_NEAR(average, rig.rsl_dbm() * 100.0, 10);
}

// ---- The waiting modes ------------------------------------------------------

TEST(FaultMode, WaitsUntilTheMotionLayerRecovers) {
  ModeRig rig;
  FaultMode fault(rig.ctx, rig.next);
  rig.motion.fault_flag = true;
  EXPECT_FALSE(rig.run_until_transition(fault, 2.0));
  rig.motion.fault_flag = false;
  ASSERT_TRUE(rig.run_until_transition(fault, 0.1));
  EXPECT_EQ(rig.next.to.back(), "monitor");
  EXPECT_EQ(rig.next.reasons.back(), "motion layer recovered");
}

TEST(FaultMode, AnInterruptedAlignmentStartsAgainWhileTheLossRemains) {
  ModeRig rig;
  rig.fade_db = 20.0;  // the beam lost: the loss remains after the fault
  rig.idle_s(3.0);
  ASSERT_TRUE(rig.rsl.alarm());
  FaultMode fault(rig.ctx, rig.next);
  rig.ctx.searching = true;  // the fault stopped a search
  fault.enter(/*interrupted=*/true);
  rig.motion.fault_flag = true;
  EXPECT_FALSE(rig.run_until_transition(fault, 1.0));
  rig.motion.fault_flag = false;
  const uint32_t alignments = rig.ctx.alignments;
  ASSERT_TRUE(rig.run_until_transition(fault, 0.1));
  EXPECT_EQ(rig.next.to.back(), "verify(deep)") << rig.next.reasons.back();
  EXPECT_EQ(rig.ctx.alignments, alignments + 1);
  EXPECT_FALSE(rig.ctx.searching);          // a fresh search: the fault's time is not its budget
  EXPECT_TRUE(rig.ctx.started_far_below);   // and "not here" means search, not fade
}

TEST(FaultMode, WithTheLinkBackItOnlyWatches) {
  ModeRig rig;
  rig.idle_s(3.0);
  FaultMode fault(rig.ctx, rig.next);
  fault.enter(/*interrupted=*/true);
  ASSERT_TRUE(rig.run_until_transition(fault, 0.1));
  EXPECT_EQ(rig.next.to.back(), "monitor");
}

TEST(FaultMode, ALevelThatFellDeepDuringTheFaultIsProbedAndSearchedOnceItClears) {
  // Soak seed 17: a 16 deg slip 11 s into a relay fault that came in
  // monitor. Back in monitor the dead link looked like a slow drop, was
  // called a fade and backed off for hours.
  ModeRig rig;
  rig.idle_s(3.0);
  ASSERT_FALSE(rig.rsl.alarm());
  FaultMode fault(rig.ctx, rig.next);
  fault.enter(/*interrupted=*/false);  // nothing under way when it came
  rig.motion.fault_flag = true;
  rig.peak_mdeg[0] = 16000;            // the slip, during the fault
  EXPECT_FALSE(rig.run_until_transition(fault, 3.0));
  ASSERT_TRUE(rig.rsl.alarm());
  rig.motion.fault_flag = false;
  ASSERT_TRUE(rig.run_until_transition(fault, 0.1));
  EXPECT_EQ(rig.next.to.back(), "verify(deep)") << rig.next.reasons.back();
  EXPECT_TRUE(rig.ctx.started_far_below);  // "not here" searches
  EXPECT_TRUE(rig.ctx.sudden_start);
}

TEST(AcquireMode, NothingFoundAboveTheFloorParksWhereTheSearchBegan) {
  ModeRig rig;
  rig.config.search_radius_mdeg = 3000;  // the beam lies beyond reach
  rig.ctx.configure(rig.config);
  rig.peak_mdeg[0] = 20000;
  rig.floor_tilt_db_per_deg = 0.5;  // the floor's best lies 1.5 dB up, at the area's edge: no beam
  rig.motion.q[0] = rig.motion.target[0] = 1200;  // where the mount points when the search begins
  rig.motion.q[1] = rig.motion.target[1] = -400;
  rig.idle_s(7.0);
  AcquireMode acquire(rig.ctx, rig.next);
  acquire.enter(false);
  ASSERT_TRUE(rig.run_until_transition(acquire, 900.0));
  EXPECT_EQ(rig.next.to.back(), "parked") << rig.next.reasons.back();
  EXPECT_EQ(rig.ctx.best_q_mdeg[0], 1200);  // not a point of the flat floor the rows crossed
  EXPECT_EQ(rig.ctx.best_q_mdeg[1], -400);
  EXPECT_EQ(rig.ctx.futile_tries, 1u);
}

TEST(ParkedMode, GoesToTheBestPositionAndRetriesBackedOff) {
  ModeRig rig;
  rig.fade_db = 10.0;  // the loss remains
  rig.idle_s(3.0);
  ASSERT_TRUE(rig.rsl.alarm());
  ParkedMode parked(rig.ctx, rig.next);
  rig.ctx.best_q_mdeg[0] = 600;
  rig.ctx.best_q_mdeg[1] = -300;
  rig.ctx.futile_tries = 2;  // the second time: twice retry_after_s
  rig.ctx.mode_ticks = 0;
  rig.tick(parked);
  EXPECT_EQ(rig.motion.target[0], 600);
  EXPECT_EQ(rig.motion.target[1], -300);
  EXPECT_FALSE(rig.run_until_transition(parked, 2 * 5.0 - 0.1));
  const uint32_t alignments = rig.ctx.alignments;
  ASSERT_TRUE(rig.run_until_transition(parked, 0.2));
  EXPECT_EQ(rig.next.to.back(), "acquire");
  EXPECT_EQ(rig.ctx.alignments, alignments + 1);
}

TEST(ParkedMode, ReturnsToMonitorWhenTheLinkComesBack) {
  ModeRig rig;
  rig.fade_db = 10.0;
  rig.idle_s(3.0);
  ParkedMode parked(rig.ctx, rig.next);
  rig.ctx.mode_ticks = 0;
  EXPECT_FALSE(rig.run_until_transition(parked, 1.0));
  rig.fade_db = 0.0;
  ASSERT_TRUE(rig.run_until_transition(parked, 4.0));
  EXPECT_EQ(rig.next.to.back(), "monitor");
  EXPECT_EQ(rig.next.reasons.back(), "RSL back within the margin");
}

// ---- The verdict on a peak --------------------------------------------------

TEST(ConcludeOnPeak, CommissioningTakesAProbedLevelWithinThePlanTolerance) {
  ModeRig rig;
  rig.idle_s(1.0);
  ConcludingMode mode(rig.ctx, rig.next);
  const int32_t level = rig.ctx.plan_cdbm - rig.config.plan_tolerance_cdb + 50;  // far below plan, within tolerance
  mode.conclude(level, /*probed=*/true);
  EXPECT_EQ(rig.next.reasons.back(), reason_text(kReference));
  EXPECT_TRUE(rig.ctx.reference_measured);
  EXPECT_EQ(rig.rsl.config().expected_rsl_cdbm, level);
  EXPECT_EQ(rig.ctx.futile_tries, 0u);
  EXPECT_TRUE(rig.ctx.has_last_good);  // the position is stored
}

TEST(ConcludeOnPeak, AnUnprobedLevelBelowTheMarginIsAFadeAndBacksOff) {
  ModeRig rig;
  rig.idle_s(1.0);
  ConcludingMode mode(rig.ctx, rig.next);
  rig.ctx.sudden_start = false;
  rig.ctx.futile_tries = 1;
  mode.conclude(rig.ctx.plan_cdbm - 500, /*probed=*/false);
  EXPECT_EQ(rig.next.to.back(), "monitor");
  EXPECT_EQ(rig.next.reasons.back(), reason_text(kFade));
  EXPECT_TRUE(rig.ctx.fade);
  EXPECT_FALSE(rig.ctx.beyond_mount);
  EXPECT_EQ(rig.ctx.futile_tries, 2u);
  EXPECT_FALSE(rig.ctx.reference_measured);
}

TEST(ConcludeOnPeak, ASuddenDropNothingRecoveredLiesBeyondTheMount) {
  ModeRig rig;
  rig.idle_s(1.0);
  ConcludingMode mode(rig.ctx, rig.next);
  rig.ctx.sudden_start = true;
  rig.ctx.trigger_level_cdbm = rig.ctx.plan_cdbm - 800;
  mode.conclude(rig.ctx.trigger_level_cdbm + 100, false);  // gained less than the margin
  EXPECT_EQ(rig.next.reasons.back(), reason_text(kBeyond));
  EXPECT_TRUE(rig.ctx.beyond_mount);

  mode.conclude(rig.ctx.trigger_level_cdbm + 400, false);  // a slip it corrected, a fade on top
  EXPECT_EQ(rig.next.reasons.back(), reason_text(kFade));
  EXPECT_FALSE(rig.ctx.beyond_mount);
}

// ---- Monitor ----------------------------------------------------------------

TEST(MonitorMode, StoresTheCommissionedPositionAfterTenSecondsAtPlan) {
  ModeRig rig;
  MonitorMode monitor(rig.ctx, rig.next);
  ASSERT_TRUE(monitor.configure());
  monitor.enter();
  EXPECT_FALSE(rig.run_until_transition(monitor, 9.0));
  EXPECT_FALSE(rig.ctx.has_last_good);
  EXPECT_FALSE(rig.run_until_transition(monitor, 2.0));
  EXPECT_TRUE(rig.ctx.has_last_good);
}

struct DropCase {
  double loss_db;
  double ramp_s;  // 0: a step
  const char* to;
};

class MonitorDrop : public ::testing::TestWithParam<DropCase> {};

TEST_P(MonitorDrop, StartsTheAlignmentTheDropCallsFor) {
  const DropCase c = GetParam();
  ModeRig rig;
  MonitorMode monitor(rig.ctx, rig.next);
  ASSERT_TRUE(monitor.configure());
  monitor.enter();
  ASSERT_FALSE(rig.run_until_transition(monitor, 8.0));
  bool moved = false;
  for (int i = 0; i < 3000 && !moved; ++i) {
    const double t_s = i / 100.0;
    rig.fade_db = c.ramp_s > 0.0 ? c.loss_db * std::min(1.0, t_s / c.ramp_s) : c.loss_db;
    moved = rig.run_until_transition(monitor, 0.01);
  }
  ASSERT_TRUE(moved);
  EXPECT_EQ(rig.next.to.back(), c.to) << rig.next.reasons.back();
  EXPECT_EQ(rig.ctx.alignments, 1u);
}

INSTANTIATE_TEST_SUITE_P(Drops, MonitorDrop,
                         ::testing::Values(DropCase{6.0, 0.0, "peak"},            // a slip within the lobe
                                           DropCase{20.0, 0.0, "verify(deep)"},   // deeper than in_lobe_drop
                                           DropCase{6.0, 12.0, "verify(slow)"}),  // rain building at 0.5 dB/s
                         [](const auto& info) { return info.index == 0 ? "step" : info.index == 1 ? "deep_step" : "ramp"; });

// ---- The moving modes -------------------------------------------------------

TEST(PeakMode, EndsOnTheBeamsPeakAndStoresIt) {
  ModeRig rig;
  rig.peak_mdeg[0] = 700;   // a slip of 0.37 HPBW on q1, 0.26 on q2: 2.5 dB
  rig.peak_mdeg[1] = -500;
  rig.idle_s(7.0);
  PeakMode peak(rig.ctx, rig.next);
  peak.enter();
  ASSERT_TRUE(rig.run_until_transition(peak, 120.0));
  EXPECT_EQ(rig.next.to.back(), "monitor");
  EXPECT_EQ(rig.next.reasons.back(), std::string("aligned on the main beam"));
  EXPECT_LT(rig.pointing_error_mdeg(), 0.1 * kHpbwDeg * 1000);  // 0.12 dB
  EXPECT_TRUE(rig.ctx.has_last_good);
}

TEST(PeakMode, ARoundThatSkippedItsSweepsKeepsAMeasuredReferenceThroughAGust) {
  // On the peak, 0.2 dB below the measured reference: nothing to gain, both
  // sweeps are skipped. A 0.8 dB gust then lowers the one dwell the round is
  // judged on; the reference must not follow it (the monitor would take the
  // next real loss for the level).
  ModeRig rig;
  rig.fade_db = 0.2;
  rig.idle_s(7.0);
  rig.ctx.reference_measured = true;
  const int32_t reference = rig.rsl.config().expected_rsl_cdbm;
  PeakMode peak(rig.ctx, rig.next);
  peak.enter();
  ASSERT_FALSE(rig.run_until_transition(peak, 0.05));
  rig.fade_db = 1.0;
  ASSERT_TRUE(rig.run_until_transition(peak, 60.0));
  EXPECT_EQ(rig.next.reasons.back(), std::string("aligned on the main beam"));
  EXPECT_EQ(rig.motion.q[0], 0);  // no sweep moved the mount
  EXPECT_EQ(rig.rsl.config().expected_rsl_cdbm, reference);
}

TEST(AcquireMode, FindsABeamSeveralBeamwidthsAwayAndHandsItToPeak) {
  ModeRig rig;
  rig.peak_mdeg[0] = 4000;  // 2.2 HPBW off: at the floor
  rig.peak_mdeg[1] = 1000;
  rig.idle_s(7.0);
  AcquireMode acquire(rig.ctx, rig.next);
  acquire.enter(false);
  ASSERT_TRUE(rig.run_until_transition(acquire, 300.0));
  EXPECT_EQ(rig.next.to.back(), "peak");
  EXPECT_EQ(rig.next.reasons.back(), std::string("main beam found: peaking"));
  EXPECT_GE(rig.rsl_dbm(), kExpectedDbm - rig.config.detect_margin_cdb / 100.0);
  EXPECT_GT(acquire.search_legs(), 0u);
}

TEST(AcquireMode, ThePeaksFirstSweepHeadsOnAlongTheLegThatSawTheBeam) {
  // A row detects the beam on the flank it climbs and brakes 0.4 deg on; it
  // goes back to where the beam was seen, and the peak's first sweep of
  // that axis heads on along the row, not the way an earlier shape probe's
  // sidelobe left it.
  ModeRig rig;
  rig.peak_mdeg[0] = 4000;
  rig.peak_mdeg[1] = 0;
  rig.idle_s(7.0);
  rig.motion.brake_overshoot_mdeg = 400.0;
  rig.ctx.sweep_direction[0] = -1;  // as a shape probe on a sidelobe may leave it
  AcquireMode acquire(rig.ctx, rig.next);
  acquire.enter(false);
  ASSERT_TRUE(rig.run_until_transition(acquire, 300.0));
  EXPECT_EQ(rig.next.to.back(), "peak") << rig.next.reasons.back();
  EXPECT_NEAR(rig.motion.q[0], rig.ctx.detect_q_mdeg[0], 1.0);
  EXPECT_EQ(rig.ctx.sweep_direction[0], 1);
}

TEST(AcquireMode, FindsAGrossSlipsBeamByItsSidelobesInAFewLines) {
  // 18 deg off: the rows are spaced by the sidelobes' reach (8.6 deg here),
  // a row that crosses them gives the beam's azimuth, a climb its elevation.
  // Rows half a beamwidth apart took 30 legs and more to get there.
  ModeRig rig;
  rig.rings = true;
  rig.peak_mdeg[0] = -14000;
  rig.peak_mdeg[1] = 11000;
  rig.idle_s(7.0);
  AcquireMode acquire(rig.ctx, rig.next);
  acquire.enter(false);
  uint32_t axis_changes = 0;
  hal::Axis connected = rig.motion.connected;
  const std::size_t before = rig.next.to.size();
  for (int i = 0; i < 900 * 100 && rig.next.to.size() == before; ++i) {
    rig.tick(acquire);
    if (rig.motion.connected != connected) ++axis_changes;
    connected = rig.motion.connected;
  }
  ASSERT_GT(rig.next.to.size(), before);
  EXPECT_EQ(rig.next.to.back(), "peak") << rig.next.reasons.back();
  EXPECT_LT(rig.pointing_error_mdeg(), kHpbwDeg * 1000);
  EXPECT_GT(acquire.row_spacing_mdeg(), 4 * 1888);  // the sidelobes' reach, not half a beamwidth
  EXPECT_LE(acquire.search_legs(), 10u);
  EXPECT_LE(axis_changes, 6u);  // relay operations: a row change, and a climb
}

TEST(AcquireMode, TheRowThroughTheStartTakesTheChordOfTheRingItIsOn) {
  // A near slip (3 deg, on a sidelobe): the first row's chord is that ring's
  // and its climb finds the beam, without sweeping the sidelobes' whole reach.
  ModeRig rig;
  rig.rings = true;
  rig.peak_mdeg[0] = 1500;
  rig.peak_mdeg[1] = -2600;
  rig.idle_s(7.0);
  AcquireMode acquire(rig.ctx, rig.next);
  acquire.enter(false);
  double farthest_mdeg = 0.0;
  ASSERT_TRUE(rig.run_watching_farthest_q1(acquire, 300.0, farthest_mdeg));
  EXPECT_EQ(rig.next.to.back(), "peak") << rig.next.reasons.back();
  EXPECT_LE(acquire.search_legs(), 4u);
  EXPECT_LT(farthest_mdeg, 8000.0);  // the sidelobes reach 11 deg from the beam
}

TEST(VerifyMode, SlopeProbeTellsMispointingFromAFade) {
  ModeRig mispointed;
  mispointed.peak_mdeg[0] = 900;  // 2.7 dB off along the connected axis
  mispointed.idle_s(7.0);
  VerifyMode verify(mispointed.ctx, mispointed.next);
  verify.enter(VerifyFor::slow_drop);
  ASSERT_TRUE(mispointed.run_until_transition(verify, 60.0));
  EXPECT_EQ(mispointed.next.to.back(), "peak") << mispointed.next.reasons.back();

  ModeRig faded;
  faded.fade_db = 6.0;  // on the peak, the path lost 6 dB
  faded.idle_s(7.0);
  VerifyMode verify_fade(faded.ctx, faded.next);
  verify_fade.enter(VerifyFor::slow_drop);
  ASSERT_TRUE(faded.run_until_transition(verify_fade, 60.0));
  EXPECT_EQ(faded.next.to.back(), "monitor") << faded.next.reasons.back();
  EXPECT_TRUE(faded.ctx.fade);
  EXPECT_LT(faded.pointing_error_mdeg(), 5.0);  // the probes came back
}

TEST(VerifyMode, JudgesTheAxisItProbedFirst) {
  // The driver on the vertical axis, mispointed along it only: one axis of
  // probes tells (the horizontal one never moves).
  ModeRig rig;
  rig.motion.connected = hal::Axis::q2;
  rig.peak_mdeg[1] = 900;
  rig.idle_s(7.0);
  VerifyMode verify(rig.ctx, rig.next);
  verify.enter(VerifyFor::slow_drop);
  double q1_travel_mdeg = 0.0;
  bool moved = false;
  for (int i = 0; i < 6000 && !moved; ++i) {
    moved = rig.run_until_transition(verify, 0.01);
    q1_travel_mdeg = std::max(q1_travel_mdeg, std::abs(rig.motion.q[0]));
  }
  ASSERT_TRUE(moved);
  EXPECT_EQ(rig.next.to.back(), "peak") << rig.next.reasons.back();
  EXPECT_EQ(q1_travel_mdeg, 0.0);
}

TEST(VerifyMode, ASecondProbeNeverReusesTheFirstsSlope) {
  // A first probe finds a steep slope on q1; the mount is then peaked and the
  // path fades. The next probe, begun on q2, must find a fade.
  ModeRig rig;
  rig.peak_mdeg[0] = 900;
  rig.idle_s(7.0);
  VerifyMode verify(rig.ctx, rig.next);
  verify.enter(VerifyFor::slow_drop);
  ASSERT_TRUE(rig.run_until_transition(verify, 60.0));
  ASSERT_EQ(rig.next.to.back(), "peak");
  rig.peak_mdeg[0] = rig.motion.q[0];  // on the peak now
  rig.fade_db = 6.0;
  rig.motion.connected = hal::Axis::q2;
  rig.idle_s(7.0);
  verify.enter(VerifyFor::slow_drop);
  ASSERT_TRUE(rig.run_until_transition(verify, 60.0));
  EXPECT_EQ(rig.next.to.back(), "monitor") << rig.next.reasons.back();
  EXPECT_TRUE(rig.ctx.fade);
}

TEST(VerifyMode, ShapeProbeSendsAFloorToTheSearch) {
  ModeRig rig;
  rig.peak_mdeg[0] = 12000;  // far off the main beam: what the mount sees is flat
  rig.idle_s(7.0);
  rig.ctx.sudden_start = true;
  VerifyMode verify(rig.ctx, rig.next);
  verify.enter(VerifyFor::deep_drop);
  ASSERT_TRUE(rig.run_until_transition(verify, 120.0));
  EXPECT_EQ(rig.next.to.back(), "acquire") << rig.next.reasons.back();
}

TEST(VerifyMode, AfterASuddenDeepDropAnInnerPairOutsideTheMainBeamsBandIsJudgedWithoutTheOuterPair) {
  // On a sidelobe ring 1.6 HPBW from the beam the +-d pair drops 3 dB, three
  // times the main beam's 1 dB: not the beam's band, but inside the wide
  // band that rules it out at once. The centre once more, drift taken out,
  // tells it: searched, the mount never out at +-2d.
  ModeRig rig;
  rig.rings = true;
  rig.peak_mdeg[0] = 3050;
  rig.idle_s(7.0);
  rig.ctx.sudden_start = true;
  rig.ctx.sudden_deep = true;
  VerifyMode verify(rig.ctx, rig.next);
  verify.enter(VerifyFor::deep_drop);
  double farthest_mdeg = 0.0;
  ASSERT_TRUE(rig.run_watching_farthest_q1(verify, 120.0, farthest_mdeg));
  EXPECT_EQ(rig.next.to.back(), "acquire") << rig.next.reasons.back();
  EXPECT_LT(farthest_mdeg, 1.5 * rig.ctx.derived.shape_probe_mdeg);
}

TEST(MonitorMode, AShapeProbeTheLevelSpoiledIsProbedAgainOnceItSettlesEvenInAFade) {
  // A sudden deep drop (a gross slip) while rain still builds: the probe's
  // two centre readings differ by more than the drop it measures. Back in
  // monitor, in a fade judged before the slip and backed off, the drop is
  // still news: once the level settles the shape is probed again, as a
  // sudden drop, not left to the fade's re-check minutes later.
  ModeRig rig;
  rig.peak_mdeg[0] = 12000;  // the beam is gone: the mount sees the floor
  rig.idle_s(7.0);
  rig.ctx.sudden_start = true;
  rig.ctx.fade = true;
  rig.ctx.futile_tries = 3;  // the fade's re-check backed off to 20 min
  VerifyMode verify(rig.ctx, rig.next);
  verify.enter(VerifyFor::deep_drop);
  bool moved_on = false;
  for (int i = 0; i < 12000 && !moved_on; ++i) {
    rig.fade_db += 0.012;  // 1.2 dB/s: rain building, spoiling the inner pair's centre readings too
    moved_on = rig.run_until_transition(verify, 0.01);
  }
  ASSERT_TRUE(moved_on);
  ASSERT_EQ(rig.next.to.back(), "monitor") << rig.next.reasons.back();
  MonitorMode monitor(rig.ctx, rig.next);
  ASSERT_TRUE(monitor.configure());
  monitor.enter();
  ASSERT_TRUE(rig.run_until_transition(monitor, 30.0)) << "left to the fade's re-check";
  EXPECT_EQ(rig.next.to.back(), "verify(deep)") << rig.next.reasons.back();
  EXPECT_TRUE(rig.ctx.sudden_start);
}

TEST(VerifyMode, BelowTheReadingsRangeNothingIsMeasuredAndItIsProbedOnceItReads) {
  // Rain took a link that came down slowly below the detector's floor: the
  // probe's means are bounds, not levels, so it judges nothing (no search on
  // a slow drop) and looks again once the reading is back in range.
  ModeRig rig;
  rig.detector_floor_dbm = -100.0;
  rig.peak_mdeg[0] = 12000;
  rig.fade_db = 40.0;  // the floor of -75 dBm at -115: read as -100
  rig.idle_s(7.0);
  ASSERT_TRUE(rig.rsl.below_range());
  VerifyMode verify(rig.ctx, rig.next);
  verify.enter(VerifyFor::deep_drop);
  ASSERT_TRUE(rig.run_until_transition(verify, 120.0));
  EXPECT_EQ(rig.next.to.back(), "monitor");
  EXPECT_NE(rig.next.reasons.back().find("below the reading's range"), std::string::npos) << rig.next.reasons.back();
  EXPECT_TRUE(rig.ctx.fade);
  MonitorMode monitor(rig.ctx, rig.next);
  ASSERT_TRUE(monitor.configure());
  monitor.enter();
  EXPECT_FALSE(rig.run_until_transition(monitor, 30.0)) << "probed again while still below range";
  rig.fade_db = 12.0;  // the rain eases: -87 dBm, a level again
  ASSERT_TRUE(rig.run_until_transition(monitor, 30.0)) << "left to the fade's re-check";
  EXPECT_EQ(rig.next.to.back(), "verify(slow)") << rig.next.reasons.back();
}

TEST(MonitorMode, AFallOntoTheDetectorsFloorIsASlipOnlyWhenNoFadeFallsThatFast) {
  // The floor is a bound: the step detectors restart on it. A slip that takes
  // the level below the floor falls faster than any fade (R = 5 dB/s) can;
  // rain reaching the floor at 2 dB/s does not, and is no sudden drop.
  for (const double rate_db_per_s : {0.0, 2.0}) {  // 0: a step
    ModeRig rig;
    rig.detector_floor_dbm = -100.0;
    MonitorMode monitor(rig.ctx, rig.next);
    ASSERT_TRUE(monitor.configure());
    monitor.enter();
    ASSERT_FALSE(rig.run_until_transition(monitor, 8.0));
    bool moved = false;
    for (int i = 0; i < 6000 && !moved; ++i) {
      const double fall_db = 70.0;  // -33.5 dBm to -103.5: read as the floor
      rig.fade_db = rate_db_per_s > 0.0 ? std::min(fall_db, rate_db_per_s * i / 100.0) : fall_db;
      moved = rig.run_until_transition(monitor, 0.01);
    }
    ASSERT_TRUE(moved);
    EXPECT_EQ(rig.ctx.sudden_start, rate_db_per_s == 0.0) << rate_db_per_s << " dB/s: " << rig.next.reasons.back();
    if (rate_db_per_s == 0.0) {
      EXPECT_EQ(rig.next.to.back(), "verify(deep)") << rig.next.reasons.back();
    }
  }
}

TEST(MonitorMode, AFallFasterThanAnyFadeIsASuddenDeepDropBehindALongFilterToo) {
  // A 1.5 dB reading gets the longest filter (0.64 s) and a narrow margin.
  // Behind it a deep step comes down over the filter's span, the step rule's
  // level "after" the slip is still falling, and in noise the rule may call
  // nothing (two of these ten noise draws before); the level then stops
  // falling and the drop was judged slow. The monitor saw the level fall
  // faster than any fade and past the main lobe's skirt: a sudden deep drop,
  // probed for the beam's shape. Rain falling as fast as any fade (R = 5
  // dB/s) by as much stays a slow drop.
  for (const bool slip : {true, false}) {
    for (unsigned seed = 1; seed <= 10; ++seed) {
      ModeRig rig;
      RslMonitor::Config rc = fake_rsl_config(kExpectedDbm, 80, 40);
      rc.window_samples = RslMonitor::kMaxWindowSamples;
      ASSERT_EQ(rig.rsl.configure(rc), hal::Status::ok);
      MonitorMode monitor(rig.ctx, rig.next);
      ASSERT_TRUE(monitor.configure());
      monitor.enter();
      std::mt19937 rng(seed);
      std::normal_distribution<double> noise_db(0.0, 1.5);
      bool raining = false;
      double rain_db = 0.0;
      const auto noisy_until_transition = [&](double seconds) {
        for (int i = 0; i < static_cast<int>(seconds * 100); ++i) {
          if (raining) rain_db = std::min(41.5, rain_db + 0.05);
          rig.fade_db = rain_db + noise_db(rng);
          if (rig.run_until_transition(monitor, 0.01)) return true;
        }
        return false;
      };
      ASSERT_FALSE(noisy_until_transition(8.0));
      if (slip) rig.peak_mdeg[0] = 20000.0;  // a gross slip: the floor's -75 dBm, 41.5 dB down at once
      raining = !slip;
      ASSERT_TRUE(noisy_until_transition(20.0));
      EXPECT_EQ(rig.ctx.sudden_deep, slip) << (slip ? "slip" : "ramp") << " seed " << seed << ": " << rig.next.reasons.back();
      if (slip) {
        EXPECT_EQ(rig.next.to.back(), "verify(deep)") << "seed " << seed << ": " << rig.next.reasons.back();
      }
    }
  }
}

TEST(VerifyMode, NoMainBeamShapeAfterAFallFasterThanAnyFadeIsSearchedEvenIfTheStepRulesCalledItSlow) {
  // The mount still on its peak; then either a slip onto a sidelobe ring's
  // top (27 dB down at once) or rain falling as fast as any fade can (5 dB/s)
  // by as much. In noise the step rules may call the slip slow: the monitor
  // saw it fall faster than any fade, past the main lobe's skirt, so a peak
  // that ends with no main-beam shape is on a sidelobe (a search). The rain
  // ramp is a fade whatever that probe says: no blind search.
  for (const bool slip : {true, false}) {
    ModeRig rig;
    rig.rings = true;
    MonitorMode monitor(rig.ctx, rig.next);
    ASSERT_TRUE(monitor.configure());
    monitor.enter();
    ASSERT_FALSE(rig.run_until_transition(monitor, 8.0));
    const double ring_top_mdeg = 1.8 * kHpbwDeg * 1000.0;  // r = 1.8: the first ring's crest
    const double fall_db = kExpectedDbm - ring_pattern_dbm(ring_top_mdeg / 1000.0);
    for (int i = 0; i < 1500; ++i) {  // 15 s: the ramp's 5.4 s and the monitor's hold
      if (slip) {
        rig.peak_mdeg[0] = ring_top_mdeg;
      } else {
        rig.fade_db = std::min(fall_db, 5.0 * i / 100.0);
      }
      rig.tick(monitor);
    }
    ASSERT_FALSE(rig.next.to.empty());
    // As the step rules call either in noise: a slow drop, the mount still on
    // its own peak as far as the alignment knows.
    rig.ctx.sudden_start = false;
    rig.ctx.sudden_deep = false;
    if (!slip) rig.peak_mdeg[0] = ring_top_mdeg;  // where a shape probe would find no main beam either
    VerifyMode verify(rig.ctx, rig.next);
    verify.enter(VerifyFor::peak_end);
    ASSERT_TRUE(rig.run_until_transition(verify, 120.0));
    EXPECT_EQ(rig.next.to.back(), slip ? "acquire" : "monitor") << (slip ? "slip: " : "ramp: ") << rig.next.reasons.back();
  }
}

// ---- In a fade: the level the beam gives now --------------------------------

TEST(AlignContext, BeamLevelIsTheFadeLevelButNeverBelowTheThreshold) {
  ModeRig rig;
  rig.config.fade_margin_cdb = 3000;
  rig.ctx.configure(rig.config);
  const int32_t reference = rig.rsl.config().expected_rsl_cdbm;
  EXPECT_EQ(rig.ctx.beam_level_cdbm(), reference);  // no fade level: the reference
  rig.ctx.has_fade_level = true;
  rig.ctx.fade_level_cdbm = reference - 2000;
  EXPECT_EQ(rig.ctx.beam_level_cdbm(), reference - 2000);
  rig.ctx.fade_level_cdbm = reference - 4500;  // below the receiver threshold: the link was up, so not so
  EXPECT_EQ(rig.ctx.beam_level_cdbm(), reference - 3000);
  rig.ctx.fade_level_cdbm = reference + 500;  // above the reference: a slip never raises the level
  EXPECT_EQ(rig.ctx.beam_level_cdbm(), reference);
}

TEST(AlignContext, TheSettledBandWidensWithTheFilteredLevelsNoise) {
  // Two filtered levels of a steady link differ by noise: 3 rms of that
  // difference, 3 sqrt 2 sigma / sqrt(window), is the band a level may move
  // within and still be settled; 0.5 dB at least.
  ModeRig rig;
  const uint32_t window = rig.rsl.config().window_samples;  // 16
  rig.config.resolution_cdb = 35;  // the quantisation's rms, 35 x 2 / 7 = 10 cdB, is the sigma floor
  rig.ctx.configure(rig.config);
  EXPECT_EQ(rig.ctx.level_band_cdb(), AlignContext::kSettledFallCdb);  // 4.24 x 10 / 4: below the floor
  rig.config.resolution_cdb = 1050;  // a reading of 10.5 dB steps: sigma 3 dB
  rig.ctx.configure(rig.config);
  const double sigma_cdb = rig.ctx.reading_sigma_cdb();
  ASSERT_GE(sigma_cdb, 300.0);
  const double band_cdb = 3.0 * std::sqrt(2.0) * sigma_cdb / std::sqrt(static_cast<double>(window));
  EXPECT_NEAR(rig.ctx.level_band_cdb(), band_cdb, band_cdb * 0.01);  // 17/4 for 3 sqrt 2: 0.2 % low
  EXPECT_GT(rig.ctx.level_band_cdb(), 2 * AlignContext::kSettledFallCdb);
}

TEST(MonitorMode, ASuddenDropInAJudgedFadeKeepsTheLevelBeforeIt) {
  ModeRig rig;
  rig.fade_db = 20.0;  // rain the supervisor had judged a fade
  rig.ctx.fade = true;
  rig.idle_s(7.0);
  MonitorMode monitor(rig.ctx, rig.next);
  ASSERT_TRUE(monitor.configure());
  monitor.enter();
  for (int i = 0; i < 300; ++i) rig.tick(monitor);
  rig.peak_mdeg[0] = 1700;  // the slip: 0.9 HPBW, 9.7 dB more
  ASSERT_TRUE(rig.run_until_transition(monitor, 10.0));
  EXPECT_EQ(rig.next.to.back(), "verify(deep)") << rig.next.reasons.back();
  EXPECT_TRUE(rig.ctx.sudden_start);
  EXPECT_TRUE(rig.ctx.has_fade_level);
  EXPECT_NEAR(rig.ctx.fade_level_cdbm, (kExpectedDbm - 20.0) * 100, 50);
}

TEST(AcquireMode, InAFadeTheBeamIsDetectedAtTheFadeLevel) {
  // 26 dB of rain: the main beam peaks 26 dB under the clear-sky reference,
  // out of reach of the detection margin. At the level the link had just
  // before the slip it is found; without that level no reading detects it,
  // and the search hands over only where its climbs' chords meet: at the
  // beam, for the peak and its probe to judge.
  for (const bool fade_level_known : {true, false}) {
    ModeRig rig;
    rig.config.fade_margin_cdb = 5150;
    rig.ctx.configure(rig.config);
    rig.fade_db = 26.0;
    rig.peak_mdeg[0] = 4000;
    rig.peak_mdeg[1] = 1000;
    rig.idle_s(7.0);
    rig.ctx.has_fade_level = fade_level_known;
    rig.ctx.fade_level_cdbm = static_cast<int32_t>((kExpectedDbm - 26.0) * 100);
    AcquireMode acquire(rig.ctx, rig.next);
    acquire.enter(false);
    const bool moved_on = rig.run_until_transition(acquire, 120.0);
    if (fade_level_known) {
      ASSERT_TRUE(moved_on);
      EXPECT_EQ(rig.next.to.back(), "peak");
      EXPECT_EQ(rig.next.reasons.back(), std::string("main beam found: peaking"));
      EXPECT_LT(rig.pointing_error_mdeg(), kHpbwDeg * 1000);
    } else {
      ASSERT_TRUE(moved_on);
      EXPECT_EQ(rig.next.to.back(), "peak");
      EXPECT_EQ(rig.next.reasons.back(), std::string("the climbs' chords meet: peaking there"))
          << "a reading 26 dB under the reference was taken for the beam";
      EXPECT_LT(rig.pointing_error_mdeg(), kHpbwDeg * 1000 / 2);
    }
  }
}

TEST(VerifyMode, ShapeProbeStopsShortOfTakingAFadedLinkDown) {
  // A slip of 0.9 HPBW in a fade that leaves the link 10 dB above its
  // threshold: the inner reading away from the beam stays 3 dB above it,
  // the outer one would fall 6 dB below.
  ModeRig rig;
  rig.config.fade_margin_cdb = 4000;
  rig.ctx.configure(rig.config);
  rig.fade_db = 20.0;
  rig.peak_mdeg[0] = 1700;
  rig.idle_s(7.0);
  rig.ctx.sudden_start = true;
  const int32_t d_mdeg = rig.ctx.derived.shape_probe_mdeg;
  VerifyMode verify(rig.ctx, rig.next);
  verify.enter(VerifyFor::deep_drop);
  const double threshold_dbm = kExpectedDbm - rig.config.fade_margin_cdb / 100.0;
  double lowest_dbm = 0.0;
  ASSERT_TRUE(rig.run_watching_lowest(verify, 120.0, lowest_dbm));
  EXPECT_GE(lowest_dbm, threshold_dbm) << "the probe took the link down; d = " << d_mdeg << " mdeg";
  EXPECT_EQ(rig.ctx.sweep_direction[0], 1);  // the beam lies towards +q1: a peak sweeps that way first
}

TEST(VerifyMode, OnThePeakWithTheOuterPairTooRiskyTheInnerPairJudgesAndNothingIsSearched) {
  // The far end turned: a sudden 24 dB loss, the mount still on its own
  // peak, the link 6 dB above its threshold. The +-2d readings could take it
  // down, so the probe stops at +-d and comes back to the centre; the inner
  // pair shows the main beam's drop and no slope: on our peak, the loss
  // beyond this mount. (Cut short, it was judged "not the main beam" and
  // searched blind.)
  ModeRig rig;
  rig.config.fade_margin_cdb = 3000;
  rig.ctx.configure(rig.config);
  rig.fade_db = 24.0;
  rig.idle_s(7.0);
  rig.ctx.sudden_start = rig.ctx.sudden_deep = true;
  VerifyMode verify(rig.ctx, rig.next);
  verify.enter(VerifyFor::deep_drop);
  const double threshold_dbm = kExpectedDbm - rig.config.fade_margin_cdb / 100.0;
  double lowest_dbm = 0.0;
  ASSERT_TRUE(rig.run_watching_lowest(verify, 120.0, lowest_dbm));
  EXPECT_GE(lowest_dbm, threshold_dbm) << "the probe took the link down";
  EXPECT_EQ(rig.next.to.back(), "monitor") << rig.next.reasons.back();
  EXPECT_NE(rig.next.reasons.back().find("beyond this mount"), std::string::npos) << rig.next.reasons.back();
  EXPECT_LT(rig.pointing_error_mdeg(), 50.0);
}

TEST(VerifyMode, AfterAShallowStepTheFloorIsTheWeathersButAfterADeepOneTheBeamMayHaveLeft) {
  // The mount on its peak, the reading below its range. A sudden drop of 2 dB
  // (a rain onset, say) left the mount on the main lobe: the floor it reads
  // later is a fade, nothing to search. A sudden drop past the main lobe's
  // skirt may have taken the beam away: that is searched.
  for (const bool deep : {false, true}) {
    ModeRig rig;
    rig.detector_floor_dbm = -100.0;
    rig.fade_db = 80.0;
    rig.idle_s(7.0);
    ASSERT_TRUE(rig.rsl.below_range());
    rig.ctx.sudden_start = true;
    rig.ctx.sudden_deep = deep;
    VerifyMode verify(rig.ctx, rig.next);
    verify.enter(VerifyFor::deep_drop);
    ASSERT_TRUE(rig.run_until_transition(verify, 120.0));
    EXPECT_EQ(rig.next.to.back(), deep ? "acquire" : "monitor") << rig.next.reasons.back();
  }
}

TEST(VerifyMode, ASlipDuringASlopeProbeIsSeenByTheProbeAndItsShapeProbedOnceItSettles) {
  // The monitor's step rules see only a still mount; a slip that comes while
  // the mount probes falls between two dwells by more than any fade (R dt)
  // and the main lobe's skirt. The re-look is a shape probe after a sudden
  // deep drop, so a floor found there is searched.
  ModeRig rig;
  rig.idle_s(7.0);
  VerifyMode verify(rig.ctx, rig.next);
  verify.enter(VerifyFor::slow_drop);
  ASSERT_FALSE(rig.run_until_transition(verify, 0.6));  // the first dwell done
  rig.peak_mdeg[0] = 12000;  // the slip: the beam is gone
  ASSERT_TRUE(rig.run_until_transition(verify, 120.0));
  EXPECT_EQ(rig.next.to.back(), "monitor") << rig.next.reasons.back();
  EXPECT_TRUE(rig.ctx.relook_pending);
  EXPECT_EQ(rig.ctx.relook_for, VerifyFor::deep_drop);
  EXPECT_TRUE(rig.ctx.sudden_deep);
  MonitorMode monitor(rig.ctx, rig.next);
  ASSERT_TRUE(monitor.configure());
  monitor.enter();
  ASSERT_TRUE(rig.run_until_transition(monitor, 30.0));
  ASSERT_EQ(rig.next.to.back(), "verify(deep)") << rig.next.reasons.back();
  VerifyMode relook(rig.ctx, rig.next);
  relook.enter(VerifyFor::deep_drop);
  ASSERT_TRUE(rig.run_until_transition(relook, 120.0));
  EXPECT_EQ(rig.next.to.back(), "acquire") << rig.next.reasons.back();
}

// A slope probe from the peak, and mid-probe the level goes below the
// reading's range where the mount points: fall_db_per_s 0 is a slip past the
// sidelobes onto a background under the detector's floor (the beam gone),
// else rain building at that rate (its onset, 3 dB, started the probe). Back in monitor with the spoiled probe's
// re-look pending, the monitor then runs alone.
void fall_to_the_floor_mid_probe(ModeRig& rig, MonitorMode& monitor, double fall_db_per_s) {
  rig.detector_floor_dbm = -100.0;
  if (fall_db_per_s > 0.0) rig.fade_db = 3.0;  // the rain's onset started the probe
  rig.idle_s(7.0);
  VerifyMode verify(rig.ctx, rig.next);
  verify.enter(VerifyFor::slow_drop);
  ASSERT_FALSE(rig.run_until_transition(verify, 0.6));  // the first dwell done
  if (fall_db_per_s == 0.0) {
    rig.peak_mdeg[0] = 12000;
    rig.fade_db = 40.0;  // the background at -115 dBm: read as the floor
  }
  bool moved_on = false;
  for (int i = 0; i < 12000 && !moved_on; ++i) {
    if (fall_db_per_s > 0.0) rig.fade_db = std::min(90.0, rig.fade_db + fall_db_per_s / 100.0);
    moved_on = rig.run_until_transition(verify, 0.01);
  }
  ASSERT_TRUE(moved_on);
  ASSERT_EQ(rig.next.to.back(), "monitor") << rig.next.reasons.back();
  ASSERT_TRUE(rig.ctx.relook_pending);
  // The fall lay seconds back when the probe ended (it took a dwell or more
  // after the fall): the levels since then are the floor's.
  if (fall_db_per_s == 0.0) rig.idle_s(8.0);
  rig.ctx.mode_ticks = 0;  // as the supervisor's switch_to()
  ASSERT_TRUE(monitor.configure());
  monitor.enter();
  if (fall_db_per_s > 0.0) {  // rain still building: on to the floor
    for (int i = 0; i < 6000 && rig.fade_db < 90.0; ++i) {
      rig.fade_db = std::min(90.0, rig.fade_db + fall_db_per_s / 100.0);
      ASSERT_FALSE(rig.run_until_transition(monitor, 0.01)) << rig.next.reasons.back();
    }
  }
  ASSERT_TRUE(rig.rsl.below_range());
}

TEST(MonitorMode, RainBuildingMidProbeOntoTheFloorIsWaitedForNotSearched) {
  // The same probe spoiled by rain at 2 dB/s down to the floor: a fade can
  // fall so, and a search in it would leave the mount off the beam when it
  // eases. The re-look waits for the reading, however long.
  ModeRig rig;
  MonitorMode monitor(rig.ctx, rig.next);
  fall_to_the_floor_mid_probe(rig, monitor, 2.0);
  EXPECT_FALSE(rig.ctx.sudden_deep);
  EXPECT_FALSE(rig.run_until_transition(monitor, 600.0)) << rig.next.reasons.back();
  EXPECT_TRUE(rig.ctx.relook_pending);
  rig.fade_db = 12.0;  // the rain eases: a level again, probed once it settles
  ASSERT_TRUE(rig.run_until_transition(monitor, 30.0));
  EXPECT_NE(rig.next.to.back().find("verify"), std::string::npos) << rig.next.reasons.back();
  EXPECT_LT(rig.pointing_error_mdeg(), 50.0);
}

TEST(MonitorMode, ASlipMidProbeOntoTheFloorIsProbedAndSearchedAfterTheFarEndsRestartNotLeft) {
  // The probe saw the level fall faster than any fade: the beam may have
  // left. At the floor the level never reads again (on the old code the
  // re-look waited for it for good: the mount stayed off the beam). The far
  // end off the air reads alike, for about a minute (kFarEndRestartS); after
  // that the shape is probed, and below range there, searched.
  ModeRig rig;
  MonitorMode monitor(rig.ctx, rig.next);
  fall_to_the_floor_mid_probe(rig, monitor, 0.0);
  EXPECT_TRUE(rig.ctx.sudden_deep);
  const double wait_s = MonitorMode::kFarEndRestartS;
  EXPECT_FALSE(rig.run_until_transition(monitor, wait_s - 1.0)) << "probed before the far end's restart: " << rig.next.reasons.back();
  ASSERT_TRUE(rig.run_until_transition(monitor, 2.0)) << "the re-look waits at the floor for good";
  ASSERT_EQ(rig.next.to.back() + ": " + rig.next.reasons.back(),
            std::string("verify(deep): ") + reason_text(AlignReason::relook_at_floor_fell_fast));
  VerifyMode relook(rig.ctx, rig.next);
  relook.enter(VerifyFor::deep_drop);
  ASSERT_TRUE(rig.run_until_transition(relook, 120.0));
  EXPECT_EQ(rig.next.to.back(), "acquire") << rig.next.reasons.back();
}

TEST(AlignContext, AFallFasterThanAnyFadeIsSeenBehindAFilterLongerThanTheLevelHistory) {
  // A slow reading's filter spans more than the level history (here 16
  // readings at a configured 2 Hz: 8 s against 6.4 s), where the filtered
  // levels judge nothing: the filter's own medians, a few update periods
  // apart, show a 40 dB step at once for what it is. Rain at the fastest
  // fade's rate (R = 5 dB/s) does not pass.
  for (const bool step : {true, false}) {
    ModeRig rig;
    RslMonitor::Config rc = fake_rsl_config(kExpectedDbm, 300, 100);
    rc.window_samples = 16;
    ASSERT_EQ(rig.rsl.configure(rc), hal::Status::ok);
    rig.config.rsl_update_hz = 2;
    rig.ctx.configure(rig.config);
    ASSERT_GE(rig.ctx.fast_fall_window_ms(), LevelHistory::kLevels * rig.ctx.levels.every_ms());
    rig.idle_s(8.0);
    int32_t before_cdbm = 0;
    int32_t fall_cdb = 0;
    EXPECT_FALSE(rig.ctx.fell_faster_than_fades(before_cdbm, fall_cdb));
    bool seen = false;
    for (int i = 0; i < 1000 && !seen; ++i) {
      rig.fade_db = step ? 40.0 : std::min(40.0, 5.0 * i / 100.0);
      rig.idle_s(0.01);
      seen = rig.ctx.fell_faster_than_fades(before_cdbm, fall_cdb);
    }
    EXPECT_EQ(seen, step);
    if (step) {
      EXPECT_NEAR(before_cdbm, kExpectedDbm * 100, 50);
      EXPECT_GT(fall_cdb, 3500);
    }
  }
}

// ---- Do no harm in a probe ----------------------------------------------------

// Time the true level spent below threshold_dbm while the mode ran, and the
// transitions it asked for, over at most seconds.
struct ProbeRun {
  bool moved_on = false;
  double below_threshold_s = 0.0;
  double lowest_q1_mdeg = 0.0;
  double highest_q1_mdeg = 0.0;
};

ProbeRun run_probe(ModeRig& rig, SupervisorMode& mode, double threshold_dbm, double seconds) {
  ProbeRun r;
  r.lowest_q1_mdeg = r.highest_q1_mdeg = rig.motion.q[0];
  for (int i = 0; i < static_cast<int>(seconds * 100) && !r.moved_on; ++i) {
    r.moved_on = rig.run_until_transition(mode, 0.01);
    if (rig.rsl_dbm() < threshold_dbm) r.below_threshold_s += 0.01;
    r.lowest_q1_mdeg = std::min(r.lowest_q1_mdeg, rig.motion.q[0]);
    r.highest_q1_mdeg = std::max(r.highest_q1_mdeg, rig.motion.q[0]);
  }
  return r;
}

// After a sudden deep drop the mount sits on the crest of a sidelobe ring,
// 1.8 HPBW off the beam, the receiver threshold fade_margin below the
// reference: the shape probe from there, and the level it began at.
ProbeRun probe_on_a_sidelobe_crest(ModeRig& rig, int32_t fade_margin_cdb, double& threshold_dbm, double& start_dbm) {
  rig.rings = true;
  rig.config.fade_margin_cdb = fade_margin_cdb;
  rig.ctx.configure(rig.config);
  rig.peak_mdeg[0] = -1.8 * kHpbwDeg * 1000;
  rig.idle_s(7.0);
  threshold_dbm = kExpectedDbm - fade_margin_cdb / 100.0;
  start_dbm = rig.rsl_dbm();
  rig.ctx.sudden_start = rig.ctx.sudden_deep = true;
  VerifyMode verify(rig.ctx, rig.next);
  verify.enter(VerifyFor::deep_drop);
  return run_probe(rig, verify, threshold_dbm, 120.0);
}

TEST(VerifyMode, ASideDwellThatTakesTheLinkDownEndsAtOnceAndTellsASidelobe) {
  // After a slip the mount sits on the crest of a sidelobe ring (1.8 HPBW
  // off the beam, 26.8 dB down) with the link up: -60.3 dBm, the threshold
  // at -66 dBm. The shape probe's +d dwell falls 7.6 dB, into the null
  // beside the crest: the link goes down there. The dwell ends at once and
  // the mount comes back; the drop it showed, at least the 5.7 dB the centre
  // had above the threshold, is beyond the main beam's 2 dB at d: not the
  // main beam, searched, without a visit to the -d side.
  // (Before: both sides dwelt, the link down at each.)
  ModeRig rig;
  double threshold_dbm = 0.0;
  double start_dbm = 0.0;
  const ProbeRun r = probe_on_a_sidelobe_crest(rig, 3250, threshold_dbm, start_dbm);  // threshold -66 dBm
  ASSERT_GT(start_dbm, threshold_dbm + 5.0);
  ASSERT_TRUE(r.moved_on);
  EXPECT_EQ(rig.next.to.back(), "acquire") << rig.next.reasons.back();
  EXPECT_LT(r.below_threshold_s, 0.3) << "the probe kept the link down";
  EXPECT_GT(r.lowest_q1_mdeg, -50.0) << "the -d side was probed after +d took the link down";
  EXPECT_LT(rig.pointing_error_mdeg() - 1.8 * kHpbwDeg * 1000, 5.0);  // back at the centre
}

TEST(VerifyMode, ASideDwellThatTakesTheLinkDownWithLittleMarginLeavesTheMountUp) {
  // As above, with a coarse reading (1 dB steps: the shape probe's drop is
  // 2 dB, d = 0.41 HPBW, into the nulls either side of the crest) and the
  // link 4 dB above its threshold at the crest. The cut tells a drop of at
  // least 4 dB less the noise (3 x 0.28 dB): no more than the main beam's
  // 4 dB at d. Nothing here tells the beam without taking the link down: no
  // blind search, the mount stays where the link is up, and says why.
  ModeRig rig;
  rig.config.resolution_cdb = 100;
  double threshold_dbm = 0.0;
  double start_dbm = 0.0;
  const ProbeRun r = probe_on_a_sidelobe_crest(rig, 3080, threshold_dbm, start_dbm);  // threshold -64.3 dBm
  ASSERT_TRUE(r.moved_on);
  EXPECT_EQ(rig.next.to.back(), "monitor") << rig.next.reasons.back();
  EXPECT_NE(rig.next.reasons.back().find("too near it to tell the beam"), std::string::npos) << rig.next.reasons.back();
  EXPECT_TRUE(rig.ctx.fade);  // looked at again backed off, as a loss this end cannot fix
  EXPECT_LT(r.below_threshold_s, 0.3);
  EXPECT_GT(r.lowest_q1_mdeg, -50.0);
  EXPECT_LT(rig.pointing_error_mdeg() - 1.8 * kHpbwDeg * 1000, 5.0);
}

TEST(VerifyMode, ASlopeProbeSideThatTakesTheLinkDownShowsMispointing) {
  // A slow drop onto the main beam's far flank, 1.27 HPBW off: -52.9 dBm,
  // the threshold 3.5 dB below. A reading with 0.6 dB steps widens the slope
  // probe to 2 x HPBW / 15 = 252 mdeg, where the flank falls 4.3 dB: the +d
  // side (away from the beam) reads the link down. The dwell ends, and the
  // drop it showed over d (3.5 dB less 3 x 0.6 dB of noise and the
  // curvature's share) is a slope of 5.9 dB/deg, beyond the 2 dB/deg worth
  // peaking: peaked, sweeping towards -q1 first.
  ModeRig rig;
  rig.config.resolution_cdb = 210;
  rig.config.fade_margin_cdb = 2290;
  rig.ctx.configure(rig.config);
  rig.peak_mdeg[0] = -2400;
  rig.idle_s(7.0);
  const double threshold_dbm = kExpectedDbm - rig.config.fade_margin_cdb / 100.0;
  ASSERT_GT(rig.rsl_dbm(), threshold_dbm + 3.0);
  VerifyMode verify(rig.ctx, rig.next);
  verify.enter(VerifyFor::slow_drop);
  const ProbeRun r = run_probe(rig, verify, threshold_dbm, 60.0);
  ASSERT_TRUE(r.moved_on);
  EXPECT_EQ(rig.next.to.back(), "peak") << rig.next.reasons.back();
  EXPECT_EQ(rig.ctx.sweep_direction[0], -1);
  EXPECT_LT(r.below_threshold_s, 0.3);
  EXPECT_GT(r.lowest_q1_mdeg, -50.0) << "the -d side was probed after +d read the link down";
}

TEST(MonitorMode, ProbesTheLevelKeepsSpoilingAreBackedOff) {
  // A level that moves whenever the mount probes (a noisy slow reading on a
  // sidelobe's flank does so all day): each probe ends "the level moved",
  // and the level settles again a few seconds later. The first re-look
  // comes once it settles; those after it wait twice as long each time,
  // not one probe every few seconds all day.
  ModeRig rig;
  rig.fade_db = 6.0;
  rig.idle_s(7.0);
  MonitorMode monitor(rig.ctx, rig.next);
  ASSERT_TRUE(monitor.configure());
  VerifyMode verify(rig.ctx, rig.next);
  SupervisorMode* mode = &verify;
  verify.enter(VerifyFor::slow_drop);
  int probes = 1;
  std::string probe_times;  // s
  double extra_db = 0.0;
  for (int i = 0; i < 60000; ++i) {  // 600 s
    extra_db = rig.motion.moving() ? extra_db + 0.1 : std::max(0.0, extra_db - 0.005);
    rig.fade_db = 6.0 + extra_db;
    const std::size_t before = rig.next.to.size();
    rig.tick(*mode);
    if (rig.next.to.size() == before) continue;
    rig.ctx.mode_ticks = 0;  // as the supervisor's switch_to()
    rig.ctx.derived = rig.ctx.derive();
    if (rig.next.to.back() == "monitor") {
      mode = &monitor;
      monitor.enter();
    } else {
      ASSERT_EQ(rig.next.to.back(), "verify(slow)") << rig.next.reasons.back();
      mode = &verify;
      verify.enter(VerifyFor::slow_drop);
      ++probes;
      probe_times += " " + std::to_string(i / 100);
    }
  }
  ASSERT_GE(rig.next.reasons.size(), 2u);
  EXPECT_EQ(rig.next.reasons[0], std::string("the level moved during the probe: looking again once it settles"));
  EXPECT_GE(probes, 4);  // still looked at
  EXPECT_LE(probes, 12) << "a spoiled probe repeated every few seconds, at" << probe_times;
  EXPECT_NE(std::find(rig.next.reasons.begin(), rig.next.reasons.end(),
                      std::string("the level moved during the probe again: looking again later, backed off")),
            rig.next.reasons.end());
}

}  // namespace
}  // namespace aa::fw
