// StepDetector alone: readings of a level through a first-order AGC
// (tau 50 ms) plus white noise, as the ODU produces them, at a given rate.
// Steps are detected within 0.5 s at 30 and 100 Hz where the noise density
// lets fades be told apart, fades (a sharp-started 5 dB/s ramp, a
// raised-cosine cell) and wind sway are not steps, and noise alone gives no
// false step in an hour.
#include "aa/fw/step_detector.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <functional>
#include <numbers>
#include <optional>
#include <random>
#include <vector>

namespace {

using aa::fw::StepDetector;

constexpr double kTauS = 0.05;
constexpr int32_t kMinDropCdb = 80;  // the supervisor's alarm margin
constexpr double kLevelDbm = -40.0;

struct Outcome {
  std::optional<double> first_step_s;  // time of the first verdict with step
  uint32_t steps = 0;                  // rising edges of the verdict
  int32_t first_drop_cdb = 0;
  uint32_t first_ago_ms = 0;
};

// loss_db(t): the level's loss at time t; readings at update_hz for duration_s.
Outcome run(double update_hz, double noise_db, uint64_t seed, double duration_s,
        const std::function<double(double)>& loss_db) {
  StepDetector detector;
  StepDetector::Config config;
  config.update_hz = static_cast<uint32_t>(update_hz);
  config.agc_tau_ms = static_cast<uint32_t>(kTauS * 1000);
  config.min_drop_cdb = kMinDropCdb;
  config.noise_cdb = static_cast<int32_t>(std::lround(noise_db * 100));
  EXPECT_TRUE(detector.configure(config));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_db);
  const double dt = 1e-3;
  const double period = 1.0 / update_hz;
  // A random phase of the reading against the disturbances.
  double next_reading = std::uniform_real_distribution<double>(0.0, period)(rng);
  double agc = kLevelDbm - loss_db(0.0);
  Outcome result;
  bool was_step = false;
  for (double t = 0.0; t < duration_s; t += dt) {
    agc += (kLevelDbm - loss_db(t) - agc) * (1.0 - std::exp(-dt / kTauS));
    if (t < next_reading) continue;
    next_reading += period;
    detector.add(static_cast<int32_t>(std::lround((agc + noise(rng)) * 100)), true);
    const StepDetector::Verdict& v = detector.verdict();
    if (v.step && !was_step) {
      ++result.steps;
      if (!result.first_step_s) {
        result.first_step_s = t;
        result.first_drop_cdb = v.drop_cdb;
        result.first_ago_ms = v.ago_ms;
      }
    }
    was_step = v.step;
  }
  return result;
}

constexpr double kSlipS = 5.0;

void expect_step_detected(double update_hz, double noise_db, double step_db, double within_s) {
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const Outcome r = run(update_hz, noise_db, seed, kSlipS + 2.0, [&](double t) { return t >= kSlipS ? step_db : 0.0; });
    ASSERT_TRUE(r.first_step_s) << update_hz << " Hz, seed " << seed;
    const double took_s = *r.first_step_s - kSlipS;
    EXPECT_GE(took_s, 0.0) << update_hz << " Hz, seed " << seed;
    EXPECT_LE(took_s, within_s) << update_hz << " Hz, seed " << seed;
    // Its size and time: within the noise of the drop's estimate, and the fall
    // placed within the gap's resolution (0.1 s: 2 AGC time constants).
    EXPECT_NEAR(r.first_drop_cdb, step_db * 100, 40 + 150 * noise_db) << update_hz << " Hz, seed " << seed;
    EXPECT_NEAR(r.first_ago_ms / 1000.0, took_s, 0.1) << update_hz << " Hz, seed " << seed;
  }
}

// 30 Hz at 0.15 dB rms and 100 Hz at 0.3 dB rms: the same noise density.
TEST(StepDetector, A1DbStepIsDetectedWithinHalfASecondAt30And100Hz) {
  expect_step_detected(30, 0.15, 1.0, 0.5);
  expect_step_detected(100, 0.3, 1.0, 0.5);
}

// Where the readings cannot tell a building fade from a step (the trend's
// slope rms, 1.22 sigma / sqrt(f) over 2 s, above 0.21 dB/s / 5: a 20 dB /
// 10 s cell then passes for one), the fast path is off: 30 Hz at 0.3 dB rms
// (0.055 dB/sqrt(Hz)) and 1.5 dB rms; 30 Hz at 0.15 and 100 Hz at 0.3 dB rms
// (0.03 dB/sqrt(Hz)) serve it. Off, not even a 3 dB step is called.
TEST(StepDetector, TheFastPathIsOffWhereFadesCannotBeToldApart) {
  StepDetector d;
  StepDetector::Config config;
  config.update_hz = 30;
  config.min_drop_cdb = kMinDropCdb;
  for (const int32_t noise_cdb : {30, 150}) {
    config.noise_cdb = noise_cdb;
    ASSERT_TRUE(d.configure(config));
    EXPECT_FALSE(d.fast()) << noise_cdb;
  }
  config.noise_cdb = 15;
  ASSERT_TRUE(d.configure(config));
  EXPECT_TRUE(d.fast());
  config.update_hz = 100;
  config.noise_cdb = 30;
  ASSERT_TRUE(d.configure(config));
  EXPECT_TRUE(d.fast());
  d.set_noise(60);  // a noisier estimate turns it off
  EXPECT_FALSE(d.fast());
  const Outcome r = run(30, 1.5, 1, kSlipS + 3.0, [](double t) { return t >= kSlipS ? 3.0 : 0.0; });
  EXPECT_EQ(r.steps, 0u);
}

void expect_no_step(double update_hz, const std::function<double(double)>& loss_db, double duration_s) {
  const double noise_db = update_hz < 100 ? 0.15 : 0.3;  // the fast path's noise density (above)
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const Outcome r = run(update_hz, noise_db, seed, duration_s, loss_db);
    EXPECT_EQ(r.steps, 0u) << update_hz << " Hz, seed " << seed << ", first at " << r.first_step_s.value_or(0) << " s: " << r.first_drop_cdb << " cdB " << r.first_ago_ms << " ms ago";
  }
}

// Rain at the fastest fade rate, 5 dB/s, starting sharply (the worst case: a
// real cell accelerates into it) for 4 s, then staying.
TEST(StepDetector, A5DbPerSecondRampIsNotAStep) {
  const auto ramp = [](double t) { return std::clamp(5.0 * (t - 3.0), 0.0, 20.0); };
  expect_no_step(30, ramp, 10.0);
  expect_no_step(100, ramp, 10.0);
}

// A rain cell: 20 dB in 10 s on a raised cosine, falling faster and faster.
TEST(StepDetector, AnAcceleratingRaisedCosineFadeIsNotAStep) {
  const auto cell = [](double t) {
    const double u = std::clamp((t - 3.0) / 10.0, 0.0, 1.0);
    return 10.0 * (1.0 - std::cos(std::numbers::pi * u));
  };
  expect_no_step(30, cell, 16.0);
  expect_no_step(100, cell, 16.0);
}

// Wind sway of a quarter and of half a beamwidth at 0.5 Hz: the loss
// 12 (theta / HPBW)^2 swings 0.75 dB and 3 dB once a second. A minute each.
TEST(StepDetector, WindSwayIsNotAStep) {
  for (const double amplitude_hpbw : {0.25, 0.5}) {
    const auto sway = [&](double t) {
      const double theta = amplitude_hpbw * std::sin(2.0 * std::numbers::pi * 0.5 * t);
      return 12.0 * theta * theta;
    };
    for (const double hz : {30.0, 100.0}) {
      uint32_t steps = 0;
      for (uint64_t seed = 1; seed <= 5; ++seed) steps += run(hz, hz < 100 ? 0.15 : 0.3, seed, 60.0, sway).steps;
      EXPECT_EQ(steps, 0u) << amplitude_hpbw << " HPBW, " << hz << " Hz";
    }
  }
}

// Noise alone, an hour at 100 Hz: no false step.
TEST(StepDetector, NoiseAloneForAnHourGivesNoStep) {
  const Outcome r = run(100, 0.3, 7, 3600.0, [](double) { return 0.0; });
  EXPECT_EQ(r.steps, 0u);
}

TEST(StepDetector, WindowsFollowTheRateAndTheNoise) {
  StepDetector d;
  StepDetector::Config c;
  c.update_hz = 1000;  // blocks of 10 readings at 100 Hz
  ASSERT_TRUE(d.configure(c));
  EXPECT_EQ(d.block_readings(), 10u);
  EXPECT_EQ(d.pre_blocks(), 100u);
  EXPECT_EQ(d.gap_blocks(), 10u);
  c.update_hz = 30;
  ASSERT_TRUE(d.configure(c));
  EXPECT_EQ(d.pre_blocks(), 30u);
  EXPECT_EQ(d.gap_blocks(), 3u);
  const std::size_t quiet = d.post_max();
  d.set_noise(150);
  EXPECT_GT(d.post_max(), quiet);  // noisier: it keeps looking longer
}

TEST(StepDetector, RejectsNonsenseConfig) {
  StepDetector d;
  StepDetector::Config c;
  c.update_hz = 0;
  EXPECT_FALSE(d.configure(c));
  c = {};
  c.min_drop_cdb = 0;
  EXPECT_FALSE(d.configure(c));
  c = {};
  c.noise_cdb = -1;
  EXPECT_FALSE(d.configure(c));
}

// Moving restarts the history: no step across a move.
TEST(StepDetector, AMoveRestartsTheHistory) {
  StepDetector d;
  ASSERT_TRUE(d.configure({}));
  for (int i = 0; i < 300; ++i) d.add(-4000 + (i % 2) * 30, true);
  d.add(-5000, false);
  for (int i = 0; i < 30; ++i) {
    d.add(-5000 + (i % 2) * 30, true);
    EXPECT_FALSE(d.verdict().step);
  }
}

// The verdict depends on the history alone, not on how many blocks came
// before it: a detector 65 436 blocks in and a new one given only the last
// kCapacity of them agree on every verdict after, through level drops of
// 1.5 dB every 7 s (the blocks around 2^16, where the prefix sums it once
// kept were renumbered, included).
TEST(StepDetector, AVerdictDependsOnTheHistoryNotOnTheBlocksBeforeIt) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 30.0);
  // A drop 30 blocks before block 2^16: it is called on sums from both sides of it.
  constexpr int kBlocks16 = 1 << 16;
  constexpr int kPhase = 1400 - (kBlocks16 - 30) % 700;
  const auto reading = [&](int i) {
    const int level_cdbm = ((i + kPhase) / 700) % 2 == 0 ? -4000 : -4150;
    return level_cdbm + static_cast<int32_t>(std::lround(noise(rng)));
  };
  constexpr int kLongRun = kBlocks16 - 100;
  std::vector<int32_t> readings;
  for (int i = 0; i < kLongRun + 3000; ++i) readings.push_back(reading(i));
  StepDetector old_one, new_one;
  ASSERT_TRUE(old_one.configure({}));
  ASSERT_TRUE(new_one.configure({}));
  for (int i = 0; i < kLongRun; ++i) old_one.add(readings[static_cast<std::size_t>(i)], true);
  for (int i = kLongRun - static_cast<int>(StepDetector::kCapacity); i < kLongRun; ++i) {
    new_one.add(readings[static_cast<std::size_t>(i)], true);
  }
  int steps = 0;
  for (std::size_t i = kLongRun; i < readings.size(); ++i) {
    old_one.add(readings[i], true);
    new_one.add(readings[i], true);
    ASSERT_EQ(old_one.verdict().step, new_one.verdict().step) << i;
    ASSERT_EQ(old_one.verdict().drop_cdb, new_one.verdict().drop_cdb) << i;
    ASSERT_EQ(old_one.verdict().ago_ms, new_one.verdict().ago_ms) << i;
    steps += old_one.verdict().step ? 1 : 0;
  }
  EXPECT_GT(steps, 0);  // the drops were called: the verdicts compared were not all "no step"
}


// A fingerprint of every verdict over long, hostile input: steps of up to
// 30 dB, ramps, readings on and past both rails, moves, noise estimates that
// change, at 30, 100 and 1000 Hz (blocks of 10). The figures are those of
// the detector on 64-bit prefix sums (before its sliding window sums): the
// same verdicts, bit for bit, over 2^17 blocks (past its 2^16-block
// renumbering), so any slip in the window sums' bookkeeping shows.
struct Fingerprint {
  uint64_t hash = 1469598103934665603ull;  // FNV-1a
  uint32_t steps = 0;                       // readings with a step verdict
};

Fingerprint fingerprint(const StepDetector::Config& config, uint64_t seed, int readings) {
  StepDetector d;
  EXPECT_TRUE(d.configure(config));
  uint64_t state = seed;
  const auto next = [&state](uint32_t range) {  // an LCG: the same numbers on every platform
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<int32_t>((state >> 33) % range);
  };
  int32_t level = -4000, ramp = 0;
  Fingerprint f;
  for (int i = 0; i < readings; ++i) {
    const int32_t event = next(4000);
    if (event < 3) level = -2000 - next(7000);              // a step anywhere
    else if (event < 6) level -= 80 + next(300);            // a small drop
    else if (event < 8) ramp = next(21) - 10;               // a ramp starts (cdB per reading)
    else if (event < 10) ramp = 0;
    else if (event == 10) d.set_noise(next(200));           // a new noise estimate
    level = std::clamp(level + ramp, -12000, 0);
    int32_t reading = level + (next(61) + next(61) + next(61) + next(61) - 120) * config.noise_cdb / 60;
    if (next(5000) == 0) reading = next(2) == 0 ? -30000 : 5000;  // off the rails
    d.add(reading, next(20000) != 0);
    const StepDetector::Verdict& v = d.verdict();
    for (const uint64_t x : {uint64_t{v.step}, static_cast<uint64_t>(static_cast<uint32_t>(v.drop_cdb)), uint64_t{v.ago_ms}}) {
      f.hash = (f.hash ^ x) * 1099511628211ull;
    }
    f.steps += v.step ? 1u : 0u;
  }
  return f;
}

TEST(StepDetector, VerdictsOverLongHostileInputAreThoseOfThePrefixSumDetector) {
  struct Case {
    uint32_t update_hz;
    int32_t noise_cdb;
    uint32_t agc_tau_ms;
    int readings;
    uint64_t hash;
    uint32_t steps;
  };
  const Case cases[] = {{100, 30, 50, 140000, 11382857495622443870ull, 301},
                        {30, 15, 50, 140000, 12008279699835865474ull, 65},
                        {1000, 30, 50, 1400000, 6164767674606304515ull, 5686},
                        {100, 5, 0, 140000, 16058351401649454108ull, 157}};
  for (const Case& c : cases) {
    StepDetector::Config config;
    config.update_hz = c.update_hz;
    config.noise_cdb = c.noise_cdb;
    config.agc_tau_ms = c.agc_tau_ms;
    const Fingerprint f = fingerprint(config, c.update_hz * 7 + static_cast<uint64_t>(c.noise_cdb), c.readings);
    EXPECT_EQ(f.hash, c.hash) << c.update_hz << " Hz, " << c.noise_cdb << " cdB";
    EXPECT_EQ(f.steps, c.steps) << c.update_hz << " Hz, " << c.noise_cdb << " cdB";
  }
}


// post_max, slope_min_post and fast over the whole noise range (0 .. 10000
// cdB, past the 32-bit square roots at 256 cdB) at 30, 100 and 1000 Hz: the
// figures of the detector that took them from its full rms tables, scanning
// every m (now: bisection on squared bounds, no root).
TEST(StepDetector, ThresholdsAcrossTheNoiseRangeAreThoseOfTheFullScan) {
  struct Case {
    uint32_t update_hz;
    int32_t noise_cdb;
    std::size_t post_max, slope_min_post;
    int fast;
  };
  const Case cases[] = {{30, 0, 20, 10, 1}, {30, 1, 20, 10, 1}, {30, 5, 20, 10, 1}, {30, 30, 27, 12, 0}, {30, 181, 80, 38, 0}, {30, 182, 80, 38, 0}, {30, 255, 80, 47, 0}, {30, 256, 80, 47, 0}, {30, 1000, 80, 80, 0}, {30, 3000, 80, 80, 0}, {30, 10000, 80, 80, 0}, {100, 0, 76, 38, 1}, {100, 1, 76, 38, 1}, {100, 5, 76, 38, 1}, {100, 30, 76, 38, 1}, {100, 181, 80, 80, 0}, {100, 182, 80, 80, 0}, {100, 255, 80, 80, 0}, {100, 256, 80, 80, 0}, {100, 1000, 80, 80, 0}, {100, 3000, 80, 80, 0}, {100, 10000, 80, 80, 0}, {1000, 0, 76, 38, 1}, {1000, 1, 76, 38, 1}, {1000, 5, 76, 38, 1}, {1000, 30, 76, 38, 1}, {1000, 181, 80, 39, 0}, {1000, 182, 80, 39, 0}, {1000, 255, 80, 49, 0}, {1000, 256, 80, 49, 0}, {1000, 1000, 80, 80, 0}, {1000, 3000, 80, 80, 0}, {1000, 10000, 80, 80, 0}};
  for (const Case& c : cases) {
    StepDetector d;
    StepDetector::Config config;
    config.update_hz = c.update_hz;
    config.noise_cdb = c.noise_cdb;
    ASSERT_TRUE(d.configure(config));
    EXPECT_EQ(d.post_max(), c.post_max) << c.update_hz << " Hz, " << c.noise_cdb << " cdB";
    EXPECT_EQ(d.slope_min_post(), c.slope_min_post) << c.update_hz << " Hz, " << c.noise_cdb << " cdB";
    EXPECT_EQ(d.fast() ? 1 : 0, c.fast) << c.update_hz << " Hz, " << c.noise_cdb << " cdB";
  }
}

}  // namespace
