// RslMonitor: code mapping, new-sample and staleness tracking, the filter
// against a double reference, the alarm against noise, fades and sustained
// drops (with the documented detection and rejection bounds asserted), the
// hysteresis, run-time changes, averaging and the readings queue.
//
// Unless a test says otherwise: supervisor and ODU both at 100 Hz, so every
// update takes one new sample and a tick is 10 ms; default Config (expected
// -40 dBm, margin 3 dB, hysteresis 1 dB, hold 2 s = 200 ticks, window 16,
// stale 100 ms).
#include "aa/fw/rsl_monitor.hpp"
#include "aa/ground/reason_text.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <optional>
#include <random>
#include <string>
#include <vector>
#include <tuple>
#include <vector>

namespace {

namespace hal = aa::hal;
using aa::fw::kRslAdcMaxCdbm;
using aa::fw::rsl_cdbm_from_code;
using aa::fw::RslMonitor;
using aa::fw::RslReading;
using aa::fw::RslStatus;
using Config = RslMonitor::Config;

constexpr uint32_t kHoldTicks = 200;  // 2000 ms at 100 Hz
constexpr uint32_t kWindow = 16;

// Exact (unrounded) HAL mapping.
double exact_cdbm(uint16_t code) {
  return hal::kRslAdcMinCdbm + static_cast<double>(code) * hal::kRslAdcSpanCdbm / hal::kRslAdcCodeMax;
}

// The code an ideal ADC reads for a level (rounded, clamped to the rails).
uint16_t code_for(double cdbm) {
  const double code = std::round((cdbm - hal::kRslAdcMinCdbm) * hal::kRslAdcCodeMax / hal::kRslAdcSpanCdbm);
  return static_cast<uint16_t>(std::clamp(code, 0.0, static_cast<double>(hal::kRslAdcCodeMax)));
}

// The highest code whose level (as the monitor converts it) is below cdbm.
uint16_t highest_code_below(int32_t cdbm) {
  auto code = static_cast<uint16_t>(code_for(cdbm) + 2);
  while (rsl_cdbm_from_code(code) >= cdbm) --code;
  return code;
}

// The lowest code whose level is above cdbm.
uint16_t lowest_code_above(int32_t cdbm) {
  auto code = static_cast<uint16_t>(code_for(cdbm) - 2);
  while (rsl_cdbm_from_code(code) <= cdbm) ++code;
  return code;
}

// Drives a monitor like the supervisor does: one update per tick, with a new
// conversion (seq + 1) or the same one again.
struct Rig {
  RslMonitor monitor;
  uint32_t seq = 0;
  uint32_t ticks = 0;

  explicit Rig(const Config& config = Config{}) { EXPECT_EQ(monitor.configure(config), hal::Status::ok); }

  void fresh(uint16_t code) {
    ++seq;
    update({code, seq}, hal::Status::ok);
  }
  void repeat(uint16_t code) { update({code, seq}, hal::Status::ok); }
  void update(const hal::RslSample& sample, hal::Status status) {
    monitor.update(sample, status);
    ++ticks;
  }
  // n new samples at one code; returns the tick of the first update that saw the
  // alarm on, if any.
  std::optional<uint32_t> run(uint16_t code, uint32_t n) {
    std::optional<uint32_t> raised;
    for (uint32_t i = 0; i < n; ++i) {
      fresh(code);
      if (!raised && monitor.alarm()) raised = ticks - 1;
    }
    return raised;
  }
};

// The filter as documented, in doubles: median of 3 (history filled with the
// first sample), then the mean of the last min(n, N) medians.
class ReferenceFilter {
 public:
  explicit ReferenceFilter(std::size_t window) : window_(window) {}
  double step(double x) {
    if (history_.empty()) history_.assign(3, x);
    history_.erase(history_.begin());
    history_.push_back(x);
    std::vector<double> sorted = history_;
    std::sort(sorted.begin(), sorted.end());
    medians_.push_back(sorted[1]);
    if (medians_.size() > window_) medians_.pop_front();
    double sum = 0.0;
    for (double m : medians_) sum += m;
    return sum / static_cast<double>(medians_.size());
  }

 private:
  std::size_t window_;
  std::vector<double> history_;
  std::deque<double> medians_;
};

// ---- Mapping -----------------------------------------------------------------

TEST(RslMonitorMapping, DocumentedCodesAreExact) {
  EXPECT_EQ(rsl_cdbm_from_code(0), -11000);
  EXPECT_EQ(rsl_cdbm_from_code(1), -10998);  // 2.442 cdB -> 2
  EXPECT_EQ(rsl_cdbm_from_code(2048), -5999);  // 5001.22 cdB -> 5001
  EXPECT_EQ(rsl_cdbm_from_code(4095), -1000);
  EXPECT_EQ(kRslAdcMaxCdbm, -1000);
}

TEST(RslMonitorMapping, EveryCodeIsRoundedToNearest) {
  for (uint32_t code = 0; code <= hal::kRslAdcCodeMax; ++code) {
    const auto c = static_cast<uint16_t>(code);
    EXPECT_LT(std::abs(rsl_cdbm_from_code(c) - exact_cdbm(c)), 0.5) << code;
    if (code > 0) {
      EXPECT_GE(rsl_cdbm_from_code(c), rsl_cdbm_from_code(static_cast<uint16_t>(code - 1)));
    }
  }
  EXPECT_EQ(rsl_cdbm_from_code(4096), -1000);  // clamped (the monitor reports such a code as a read error)
}

TEST(RslMonitorMapping, RailsAreFlagged) {
  Rig rig;
  rig.fresh(0);
  EXPECT_EQ(rig.monitor.status(), RslStatus::rail_low);
  EXPECT_FALSE(rig.monitor.valid());
  EXPECT_EQ(rig.monitor.latest_cdbm(), -11000);
  rig.fresh(1);
  EXPECT_EQ(rig.monitor.status(), RslStatus::ok);
  EXPECT_TRUE(rig.monitor.valid());
  EXPECT_EQ(rig.monitor.latest_cdbm(), -10998);
  rig.fresh(2048);
  EXPECT_EQ(rig.monitor.status(), RslStatus::ok);
  EXPECT_EQ(rig.monitor.latest_cdbm(), -5999);
  rig.fresh(4095);
  EXPECT_EQ(rig.monitor.status(), RslStatus::rail_high);
  EXPECT_FALSE(rig.monitor.valid());
  EXPECT_EQ(rig.monitor.latest_cdbm(), -1000);
  rig.fresh(4094);
  EXPECT_EQ(rig.monitor.status(), RslStatus::ok);
}

// ---- New samples, staleness, read errors ----------------------------------------

TEST(RslMonitorSamples, StartsStaleAndIgnoresSeqZero) {
  RslMonitor monitor;
  EXPECT_EQ(monitor.status(), RslStatus::stale);
  EXPECT_FALSE(monitor.valid());
  EXPECT_FALSE(monitor.alarm());
  EXPECT_EQ(monitor.filtered_cdbm(), hal::kRslAdcMinCdbm);
  monitor.update({2048, 0}, hal::Status::ok);  // nothing converted yet
  EXPECT_EQ(monitor.sample_count(), 0u);
  EXPECT_EQ(monitor.status(), RslStatus::stale);
  monitor.update({2048, 7}, hal::Status::ok);  // any other seq is a conversion
  EXPECT_EQ(monitor.sample_count(), 1u);
  EXPECT_EQ(monitor.status(), RslStatus::ok);
  EXPECT_EQ(monitor.filtered_cdbm(), -5999);
}

TEST(RslMonitorSamples, OnlyNewSamplesAreCounted) {
  Rig rig;
  rig.fresh(2000);
  for (int i = 0; i < 5; ++i) rig.repeat(3000);  // same seq: not a new conversion, ignored
  EXPECT_EQ(rig.monitor.sample_count(), 1u);
  EXPECT_EQ(rig.monitor.latest_cdbm(), rsl_cdbm_from_code(2000));
  EXPECT_EQ(rig.monitor.filtered_cdbm(), rsl_cdbm_from_code(2000));
  EXPECT_EQ(rig.monitor.average_count(), 1u);
  EXPECT_EQ(rig.monitor.readings_pending(), 1u);
  rig.fresh(2001);
  EXPECT_EQ(rig.monitor.sample_count(), 2u);
  EXPECT_EQ(rig.monitor.missed_samples(), 0u);
  // no_data: no new conversion, no error.
  rig.update({2500, rig.seq + 1}, hal::Status::no_data);
  EXPECT_EQ(rig.monitor.sample_count(), 2u);
  EXPECT_EQ(rig.monitor.status(), RslStatus::ok);
  EXPECT_EQ(rig.monitor.read_errors(), 0u);
  // A jump of seq: one sample, the skipped conversions counted.
  rig.seq += 3;
  rig.fresh(2002);
  EXPECT_EQ(rig.monitor.sample_count(), 3u);
  EXPECT_EQ(rig.monitor.missed_samples(), 3u);
}

TEST(RslMonitorSamples, SeqWrapIsANewSample) {
  Rig rig;
  rig.seq = 0xFFFF'FFFEu;
  rig.fresh(2000);  // 0xFFFFFFFF
  rig.fresh(2000);  // 0
  rig.fresh(2000);  // 1
  EXPECT_EQ(rig.monitor.sample_count(), 3u);
  EXPECT_EQ(rig.monitor.missed_samples(), 0u);
}

TEST(RslMonitorSamples, StaleAfterStaleMsWithoutANewSample) {
  Rig rig;  // 100 Hz, stale_ms 100: stale once the last sample is more than 10 ticks old
  rig.fresh(2000);
  for (int age = 1; age <= 10; ++age) {
    rig.repeat(2000);
    EXPECT_EQ(rig.monitor.status(), RslStatus::ok) << age;
  }
  rig.repeat(2000);  // 110 ms
  EXPECT_EQ(rig.monitor.status(), RslStatus::stale);
  EXPECT_FALSE(rig.monitor.valid());
  for (int i = 0; i < 100; ++i) rig.repeat(2000);
  EXPECT_EQ(rig.monitor.status(), RslStatus::stale);
  // Recovery restarts the filter: it shows the new level at once.
  rig.fresh(3000);
  EXPECT_EQ(rig.monitor.status(), RslStatus::ok);
  EXPECT_EQ(rig.monitor.filtered_cdbm(), rsl_cdbm_from_code(3000));
}

TEST(RslMonitorSamples, StaleInMillisecondsAtAFasterTick) {
  Config config;
  config.tick_hz = 1000;
  config.stale_ms = 35;
  Rig rig(config);
  rig.fresh(2000);
  for (int ms = 1; ms <= 35; ++ms) {
    rig.repeat(2000);
    ASSERT_EQ(rig.monitor.status(), RslStatus::ok) << ms;
  }
  rig.repeat(2000);
  EXPECT_EQ(rig.monitor.status(), RslStatus::stale);
}

TEST(RslMonitorSamples, ReadErrorsAreInvalidAndIgnored) {
  Rig rig;
  rig.fresh(2000);
  rig.update({3000, rig.seq + 1}, hal::Status::io_error);  // sample must not be looked at
  EXPECT_EQ(rig.monitor.status(), RslStatus::read_error);
  EXPECT_FALSE(rig.monitor.valid());
  EXPECT_EQ(rig.monitor.sample_count(), 1u);
  EXPECT_EQ(rig.monitor.latest_cdbm(), rsl_cdbm_from_code(2000));
  EXPECT_EQ(rig.monitor.read_errors(), 1u);
  rig.repeat(2000);  // the next good read, even without a new conversion
  EXPECT_EQ(rig.monitor.status(), RslStatus::ok);
  // A code the 12-bit ADC cannot produce is a read error too.
  rig.update({4096, rig.seq + 1}, hal::Status::ok);
  EXPECT_EQ(rig.monitor.status(), RslStatus::read_error);
  EXPECT_EQ(rig.monitor.sample_count(), 1u);
  EXPECT_EQ(rig.monitor.read_errors(), 2u);
  // A read error outranks stale.
  for (int i = 0; i < 20; ++i) rig.update({0, 0}, hal::Status::io_error);
  EXPECT_EQ(rig.monitor.status(), RslStatus::read_error);
  rig.repeat(2000);
  EXPECT_EQ(rig.monitor.status(), RslStatus::stale);
}

// ---- Filter --------------------------------------------------------------------

TEST(RslMonitorFilter, MatchesTheDoubleReference) {
  std::mt19937_64 rng(12345);
  std::uniform_int_distribution<int> around(2200, 2400);
  std::uniform_int_distribution<int> any(0, hal::kRslAdcCodeMax);
  std::bernoulli_distribution spike(0.05);
  for (uint32_t window : {1u, 2u, 5u, 16u, 64u}) {
    Config config;
    config.window_samples = window;
    Rig rig(config);
    ReferenceFilter reference(window);
    for (int i = 0; i < 3000; ++i) {
      const auto code = static_cast<uint16_t>(spike(rng) ? any(rng) : around(rng));
      rig.fresh(code);
      const double expected = reference.step(rsl_cdbm_from_code(code));
      ASSERT_LE(std::abs(rig.monitor.filtered_cdbm() - expected), 0.5) << "window " << window << " sample " << i;
    }
  }
}

TEST(RslMonitorFilter, SingleSpikesDoNotMoveIt) {
  Rig rig;
  const uint16_t level = code_for(-4100);
  rig.run(level, 40);
  const int32_t steady = rig.monitor.filtered_cdbm();
  EXPECT_EQ(steady, rsl_cdbm_from_code(level));
  for (uint16_t spike : {uint16_t{0}, uint16_t{4095}, code_for(-6000), code_for(-2000)}) {
    rig.fresh(spike);
    EXPECT_EQ(rig.monitor.latest_cdbm(), rsl_cdbm_from_code(spike));
    EXPECT_EQ(rig.monitor.filtered_cdbm(), steady);
    for (int i = 0; i < 3; ++i) {
      rig.fresh(level);
      EXPECT_EQ(rig.monitor.filtered_cdbm(), steady);
    }
  }
}

TEST(RslMonitorFilter, StepSettlesAfterWindowPlusOneSamples) {
  Rig rig;
  const uint16_t high = code_for(-4100);
  const uint16_t low = code_for(-4700);
  rig.run(high, 40);
  rig.fresh(low);  // s0: the median still holds the old level
  EXPECT_EQ(rig.monitor.filtered_cdbm(), rsl_cdbm_from_code(high));
  for (uint32_t k = 1; k < kWindow; ++k) {
    rig.fresh(low);
    EXPECT_GT(rig.monitor.filtered_cdbm(), rsl_cdbm_from_code(low)) << k;
  }
  rig.fresh(low);  // s_N
  EXPECT_EQ(rig.monitor.filtered_cdbm(), rsl_cdbm_from_code(low));
}

// ---- Alarm -----------------------------------------------------------------------

// An ODU reading: the level plus Gaussian noise, quantised to its 0.1 dB.
struct NoisyOdu {
  std::mt19937_64 rng;
  std::normal_distribution<double> noise{0.0, 30.0};  // 0.3 dB rms
  explicit NoisyOdu(uint64_t seed) : rng(seed) {}
  uint16_t code(double level_cdbm) { return code_for(std::round((level_cdbm + noise(rng)) / 10.0) * 10.0); }
};

TEST(RslMonitorAlarm, NoiseAroundOneDbBelowPlanNeverAlarmsInTenMinutes) {
  Rig rig;  // expected -40 dBm, margin 3 dB
  NoisyOdu odu(2024);
  const double level = -4100.0;  // 1 dB below plan
  double sum = 0.0;
  double sum_sq = 0.0;
  int32_t lowest = 0;
  constexpr int kTicks = 10 * 60 * 100;
  for (int i = 0; i < kTicks; ++i) {
    rig.fresh(odu.code(level));
    ASSERT_FALSE(rig.monitor.alarm()) << "tick " << i;
    ASSERT_TRUE(rig.monitor.valid());
    if (i >= 20) {
      const double f = rig.monitor.filtered_cdbm();
      sum += f;
      sum_sq += f * f;
      lowest = std::min(lowest, rig.monitor.filtered_cdbm());
    }
  }
  const double n = kTicks - 20;
  const double mean = sum / n;
  const double rms = std::sqrt(sum_sq / n - mean * mean);
  EXPECT_NEAR(mean, level, 3.0);
  EXPECT_LT(rms, 15.0);  // ~30 / sqrt(16) plus correlation of the median
  EXPECT_GT(lowest, rig.monitor.threshold_cdbm());
  EXPECT_NEAR(rig.monitor.drop_cdb(), 100, 40);
}

TEST(RslMonitorAlarm, BriefTenDbFadeNeverAlarms) {
  Rig rig;
  NoisyOdu odu(7);
  bool filter_went_below = false;
  for (int repeat = 0; repeat < 20; ++repeat) {
    for (int i = 0; i < 300; ++i) {
      rig.fresh(odu.code(-4100.0));
      ASSERT_FALSE(rig.monitor.alarm());
    }
    for (int i = 0; i < 50; ++i) {  // 0.5 s at 10 dB below
      rig.fresh(odu.code(-5100.0));
      filter_went_below |= rig.monitor.filtered_cdbm() < rig.monitor.threshold_cdbm();
      ASSERT_FALSE(rig.monitor.alarm());
    }
  }
  EXPECT_TRUE(filter_went_below);  // the hold, not the filter, rejected it
}

// Documented rejection bound: a fade of F samples never alarms when
// (F + N - 1) * T_s <= hold_ms, i.e. F <= 185 with the defaults. It is tight for a
// dropout to the low rail (one such median pulls the average below).
TEST(RslMonitorAlarm, FadeRejectionBoundIsTight) {
  const uint16_t level = code_for(-4100);
  const uint32_t longest_rejected = kHoldTicks - kWindow + 1;
  {
    Rig rig;
    rig.run(level, 100);
    EXPECT_FALSE(rig.run(0, longest_rejected).has_value());
    EXPECT_FALSE(rig.run(level, 100).has_value());
  }
  {
    Rig rig;
    rig.run(level, 100);
    EXPECT_FALSE(rig.run(0, longest_rejected + 1).has_value());
    EXPECT_TRUE(rig.run(level, 100).has_value());  // raised as the dropout ends, within the filter's memory
  }
}

TEST(RslMonitorAlarm, SustainedSixDbDropAlarmsWithinTheBound) {
  for (uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
    Rig rig;
    NoisyOdu odu(seed);
    for (int i = 0; i < 500; ++i) {
      rig.fresh(odu.code(-4100.0));
      ASSERT_FALSE(rig.monitor.alarm());
    }
    const uint32_t s0 = rig.ticks;  // the update that takes the first low sample
    std::optional<uint32_t> raised;
    for (int i = 0; i < 1000 && !raised; ++i) {
      rig.fresh(odu.code(-4700.0));  // 7 dB below plan, 4 dB below the threshold
      if (rig.monitor.alarm()) raised = rig.ticks - 1;
    }
    ASSERT_TRUE(raised.has_value());
    const uint32_t latency = *raised - s0;
    EXPECT_LE(latency, kWindow + kHoldTicks) << "seed " << seed;  // N T_s + hold: 2.16 s
    EXPECT_GE(latency, kHoldTicks) << "seed " << seed;             // never before the hold
    EXPECT_EQ(rig.monitor.drop_cdb(), rig.monitor.config().expected_rsl_cdbm - rig.monitor.filtered_cdbm());
    EXPECT_NEAR(rig.monitor.drop_cdb(), 700, 40);
  }
}

// The worst case: a drop to just below the threshold from well above it crosses
// only when the window is full of low medians, so the bound is met with equality.
TEST(RslMonitorAlarm, DetectionBoundIsTight) {
  for (uint32_t window : {1u, 4u, 16u, 64u}) {
    Config config;
    config.window_samples = window;
    Rig rig(config);
    rig.run(code_for(-4100), 200);
    const uint32_t s0 = rig.ticks;
    const auto raised = rig.run(highest_code_below(rig.monitor.threshold_cdbm()), 1000);
    ASSERT_TRUE(raised.has_value());
    EXPECT_EQ(*raised - s0, window + kHoldTicks) << window;
  }
}

TEST(RslMonitorAlarm, BoundHoldsInMillisecondsWithATenfoldTick) {
  Config config;
  config.tick_hz = 1000;  // ODU at 100 Hz: a new sample every 10th update
  config.hold_ms = 1500;
  Rig rig(config);
  std::optional<uint32_t> raised;
  auto ten_ticks = [&](uint16_t code) {
    rig.fresh(code);
    for (int i = 0; i < 10; ++i) {
      if (i > 0) rig.repeat(code);
      if (!raised && rig.monitor.alarm()) raised = rig.ticks - 1;
    }
  };
  for (int i = 0; i < 100; ++i) ten_ticks(code_for(-4100));
  ASSERT_FALSE(raised.has_value());
  const uint32_t s0 = rig.ticks;
  const uint16_t low = highest_code_below(rig.monitor.threshold_cdbm());
  for (int i = 0; i < 1000 && !raised; ++i) ten_ticks(low);
  ASSERT_TRUE(raised.has_value());
  // N T_s + hold = 16 x 10 ms + 1500 ms, in 1 ms ticks; the worst case meets it.
  EXPECT_EQ(*raised - s0, kWindow * 10 + 1500);
}

TEST(RslMonitorAlarm, LostLinkAtTheLowRailAlarms) {
  Rig rig;
  rig.run(code_for(-4100), 100);
  const uint32_t s0 = rig.ticks;
  const auto raised = rig.run(0, 500);
  ASSERT_TRUE(raised.has_value());
  EXPECT_LE(*raised - s0, kWindow + kHoldTicks);
  EXPECT_EQ(rig.monitor.status(), RslStatus::rail_low);
}

TEST(RslMonitorRange, AReadingAtTheDetectorsFloorIsABoundNotALevel) {
  Rig rig;  // the ODU reads -100 .. -20 dBm
  rig.run(code_for(-4100), 100);
  EXPECT_FALSE(rig.monitor.below_range());
  EXPECT_FALSE(rig.monitor.clipped());
  rig.monitor.start_average();
  const auto raised = rig.run(code_for(-10000), 300);  // the link lost: the detector's floor
  EXPECT_TRUE(raised.has_value()) << "a reading at the floor still raises the alarm";
  EXPECT_TRUE(rig.monitor.below_range());
  EXPECT_TRUE(rig.monitor.clipped());
  EXPECT_TRUE(rig.monitor.valid()) << "the floor is a reading, not a broken sensor";
  rig.fresh(code_for(-9000));  // above the floor again: a level
  EXPECT_FALSE(rig.monitor.below_range());
  EXPECT_EQ(rig.monitor.average_count(), 301u);
  EXPECT_EQ(rig.monitor.average_bound_count(), 300u);
  RslReading reading;
  std::vector<RslReading> readings;
  while (rig.monitor.pop_reading(reading)) readings.push_back(reading);
  ASSERT_GE(readings.size(), 2u);
  EXPECT_TRUE(readings[readings.size() - 2].below_range);
  EXPECT_FALSE(readings.back().below_range);
  rig.fresh(0);  // the low rail lies below the floor too
  EXPECT_TRUE(rig.monitor.below_range());
  rig.fresh(code_for(-2000));  // the top: clipped, not below
  EXPECT_TRUE(rig.monitor.clipped());
  EXPECT_FALSE(rig.monitor.below_range());
}

TEST(RslMonitorRange, ARangeThatHidesTheAlarmOrThePlanIsRefused) {
  Config c;
  c.floor_cdbm = c.expected_rsl_cdbm - c.alarm_margin_cdb;  // the alarm could never be raised
  EXPECT_EQ(std::string(aa::fw::reason_text(RslMonitor::check_config(c).field)), "floor_cdbm");
  c = Config{};
  c.floor_cdbm = RslMonitor::range_low_cdbm(c.adc) - 500;  // beyond what the ADC maps: its rail is the floor
  EXPECT_TRUE(RslMonitor::check_config(c).ok());
  EXPECT_EQ(RslMonitor::floor_of(c), RslMonitor::range_low_cdbm(c.adc));
  c = Config{};
  c.ceiling_cdbm = c.expected_rsl_cdbm;  // the plan always reads as the top
  EXPECT_EQ(std::string(aa::fw::reason_text(RslMonitor::check_config(c).field)), "ceiling_cdbm");
  EXPECT_TRUE(RslMonitor::check_config(Config{}).ok());
}

TEST(RslMonitorAlarm, ClearsOnlyAboveThresholdPlusHysteresis) {
  Rig rig;
  const int32_t threshold = rig.monitor.threshold_cdbm();  // -4300
  const int32_t clear = rig.monitor.clear_cdbm();          // -4200
  EXPECT_EQ(threshold, -4300);
  EXPECT_EQ(clear, -4200);
  rig.run(code_for(-4100), 50);
  ASSERT_TRUE(rig.run(code_for(-5000), 300).has_value());
  // Back above the threshold but not above the clear level: stays on.
  rig.run(lowest_code_above(threshold), 300);
  EXPECT_TRUE(rig.monitor.alarm());
  rig.run(highest_code_below(clear + 1), 300);  // at most the clear level
  EXPECT_LE(rig.monitor.filtered_cdbm(), clear);
  EXPECT_TRUE(rig.monitor.alarm());
  // The first update that sees filtered > clear clears it (no hold on clearing).
  const uint16_t above = lowest_code_above(clear);
  for (int i = 0; i < 100 && rig.monitor.alarm(); ++i) {
    rig.fresh(above);
    EXPECT_EQ(rig.monitor.alarm(), rig.monitor.filtered_cdbm() <= clear);
  }
  EXPECT_FALSE(rig.monitor.alarm());
}

TEST(RslMonitorAlarm, StaleFreezesTheAlarmAndItsHold) {
  Rig rig;
  rig.run(code_for(-4100), 50);
  const uint16_t low = code_for(-5000);
  rig.run(low, 100);  // the filter is below well within these; hold half run
  EXPECT_FALSE(rig.monitor.alarm());
  for (int i = 0; i < 1000; ++i) rig.repeat(low);  // stale: no alarm however long
  EXPECT_EQ(rig.monitor.status(), RslStatus::stale);
  EXPECT_FALSE(rig.monitor.alarm());
  // The hold resumes where it froze (about 110 ticks done), it does not restart.
  const uint32_t recovered = rig.ticks;
  const auto raised = rig.run(low, 300);
  ASSERT_TRUE(raised.has_value());
  EXPECT_LT(*raised - recovered, kHoldTicks - 50);
  rig.run(code_for(-4100), 40);
  EXPECT_FALSE(rig.monitor.alarm());
  // An alarm that is on stays on while stale.
  rig.run(low, 300);
  ASSERT_TRUE(rig.monitor.alarm());
  for (int i = 0; i < 100; ++i) rig.repeat(code_for(-4100));
  EXPECT_EQ(rig.monitor.status(), RslStatus::stale);
  EXPECT_TRUE(rig.monitor.alarm());
}

// The ADC's 32-bit conversion counter may start anywhere: a script of a
// drop, a stale gap, a recovery and a clear gives the same alarm, status and
// level on every tick with seq started 150 samples before the wrap (it wraps
// across the two missed conversions, in the hold) as from zero.
TEST(RslMonitorAlarm, HoldAndStaleTimingAreTheSameAcrossTheSeqWrap) {
  const auto trace = [](uint32_t start_seq) {
    Rig rig;
    rig.seq = start_seq;
    std::vector<std::tuple<bool, RslStatus, int32_t, uint32_t>> out;
    const auto step = [&](bool fresh, uint16_t code) {
      fresh ? rig.fresh(code) : rig.repeat(code);
      out.emplace_back(rig.monitor.alarm(), rig.monitor.status(), rig.monitor.filtered_cdbm(), rig.monitor.missed_samples());
    };
    const uint16_t low = code_for(-5000);
    for (int i = 0; i < 50; ++i) step(true, code_for(-4100));
    for (int i = 0; i < 100; ++i) step(true, low);
    for (int i = 0; i < 30; ++i) step(false, low);  // stale in the hold
    rig.seq += 2;                                   // two conversions missed
    for (int i = 0; i < 300; ++i) step(true, low);
    for (int i = 0; i < 100; ++i) step(true, code_for(-4100));
    return out;
  };
  const auto from_zero = trace(0);
  EXPECT_FALSE(std::get<0>(from_zero[149]));
  EXPECT_EQ(std::get<1>(from_zero[179]), RslStatus::stale);
  EXPECT_TRUE(std::get<0>(from_zero[479]));  // raised in the low run
  EXPECT_FALSE(std::get<0>(from_zero.back()));
  EXPECT_EQ(std::get<3>(from_zero.back()), 2u);
  EXPECT_EQ(trace(0xFFFF'FFFFu - 150), from_zero);
}

// ---- Configuration ----------------------------------------------------------------

void expect_same(const Config& a, const Config& b) {
  EXPECT_EQ(a.tick_hz, b.tick_hz);
  EXPECT_EQ(a.expected_rsl_cdbm, b.expected_rsl_cdbm);
  EXPECT_EQ(a.alarm_margin_cdb, b.alarm_margin_cdb);
  EXPECT_EQ(a.hysteresis_cdb, b.hysteresis_cdb);
  EXPECT_EQ(a.hold_ms, b.hold_ms);
  EXPECT_EQ(a.window_samples, b.window_samples);
  EXPECT_EQ(a.stale_ms, b.stale_ms);
}

TEST(RslMonitorConfig, DefaultsAreValidAndDocumented) {
  RslMonitor monitor;
  const Config& c = monitor.config();
  EXPECT_EQ(c.tick_hz, 100u);
  EXPECT_EQ(c.expected_rsl_cdbm, -4000);
  EXPECT_EQ(c.alarm_margin_cdb, 300);
  EXPECT_EQ(c.hysteresis_cdb, 100);
  EXPECT_EQ(c.hold_ms, 2000u);
  EXPECT_EQ(c.window_samples, 16u);
  EXPECT_EQ(c.stale_ms, 100u);
  EXPECT_EQ(monitor.configure(Config{}), hal::Status::ok);
  EXPECT_EQ(monitor.configure(monitor.config()), hal::Status::ok);  // aliasing is fine
  expect_same(monitor.config(), Config{});
}

TEST(RslMonitorConfig, NonsenseIsRejectedAndChangesNothing) {
  Config good;
  good.expected_rsl_cdbm = -5000;
  good.window_samples = 8;
  std::vector<Config> bad;
  auto with = [&](auto change) {
    Config c = good;
    change(c);
    bad.push_back(c);
  };
  with([](Config& c) { c.tick_hz = 0; });
  with([](Config& c) { c.tick_hz = 100'001; });
  with([](Config& c) { c.expected_rsl_cdbm = -11001; });
  with([](Config& c) { c.expected_rsl_cdbm = -999; });
  with([](Config& c) { c.expected_rsl_cdbm = -10800; });  // threshold -111 dBm: never raised
  with([](Config& c) { c.expected_rsl_cdbm = -10700; });  // threshold at the low rail
  with([](Config& c) {
    c.expected_rsl_cdbm = -1000;
    c.hysteresis_cdb = 300;  // clear level at the high rail: never cleared
  });
  with([](Config& c) { c.alarm_margin_cdb = 0; });
  with([](Config& c) { c.alarm_margin_cdb = -300; });
  with([](Config& c) { c.alarm_margin_cdb = 10'001; });
  with([](Config& c) { c.hysteresis_cdb = -1; });
  with([](Config& c) { c.hysteresis_cdb = 301; });  // clear level above plan
  with([](Config& c) { c.hold_ms = 600'001; });
  with([](Config& c) { c.window_samples = 0; });
  with([](Config& c) { c.window_samples = RslMonitor::kMaxWindowSamples + 1; });
  with([](Config& c) { c.stale_ms = 0; });
  with([](Config& c) { c.stale_ms = 60'001; });
  with([](Config& c) {
    c.tick_hz = 10;
    c.stale_ms = 99;  // below one tick period
  });

  Rig rig(good);
  rig.run(code_for(-5100), 30);
  const int32_t filtered = rig.monitor.filtered_cdbm();
  for (std::size_t i = 0; i < bad.size(); ++i) {
    EXPECT_EQ(rig.monitor.configure(bad[i]), hal::Status::out_of_range) << i;
    expect_same(rig.monitor.config(), good);
    EXPECT_EQ(rig.monitor.sample_count(), 30u);
    EXPECT_EQ(rig.monitor.filtered_cdbm(), filtered);
  }
  // Edges that are fine.
  Config edge = good;
  edge.tick_hz = 10;
  edge.stale_ms = 100;
  edge.hold_ms = 0;
  edge.hysteresis_cdb = edge.alarm_margin_cdb;
  edge.window_samples = RslMonitor::kMaxWindowSamples;
  EXPECT_EQ(rig.monitor.configure(edge), hal::Status::ok);
  // A good configure restarts everything.
  EXPECT_EQ(rig.monitor.sample_count(), 0u);
  EXPECT_EQ(rig.monitor.status(), RslStatus::stale);
  EXPECT_EQ(rig.monitor.readings_pending(), 0u);
  EXPECT_EQ(rig.monitor.average_count(), 0u);
}

TEST(RslMonitorConfig, SetExpectedAndThresholdsAreValidated) {
  Rig rig;
  EXPECT_EQ(rig.monitor.set_expected(-10701), hal::Status::out_of_range);  // threshold below the rail
  EXPECT_EQ(rig.monitor.set_expected(-10700), hal::Status::out_of_range);  // at it
  EXPECT_EQ(rig.monitor.set_expected(-800), hal::Status::out_of_range);    // beyond the ADC range
  EXPECT_EQ(rig.monitor.set_expected(-1000), hal::Status::ok);             // clear -1200
  EXPECT_EQ(rig.monitor.set_expected(-10699), hal::Status::ok);
  EXPECT_EQ(rig.monitor.threshold_cdbm(), -10999);
  EXPECT_EQ(rig.monitor.set_expected(-5500), hal::Status::ok);
  EXPECT_EQ(rig.monitor.config().expected_rsl_cdbm, -5500);
  EXPECT_EQ(rig.monitor.threshold_cdbm(), -5800);
  EXPECT_EQ(rig.monitor.clear_cdbm(), -5700);

  EXPECT_EQ(rig.monitor.set_thresholds(0, 0, 1000), hal::Status::out_of_range);
  EXPECT_EQ(rig.monitor.set_thresholds(300, 301, 1000), hal::Status::out_of_range);
  EXPECT_EQ(rig.monitor.set_thresholds(300, -1, 1000), hal::Status::out_of_range);
  EXPECT_EQ(rig.monitor.set_thresholds(300, 100, 600'001), hal::Status::out_of_range);
  EXPECT_EQ(rig.monitor.set_thresholds(5500, 100, 1000), hal::Status::out_of_range);  // threshold at the rail
  EXPECT_EQ(rig.monitor.config().alarm_margin_cdb, 300);
  EXPECT_EQ(rig.monitor.config().hysteresis_cdb, 100);
  EXPECT_EQ(rig.monitor.config().hold_ms, 2000u);
  EXPECT_EQ(rig.monitor.set_thresholds(500, 200, 1000), hal::Status::ok);
  EXPECT_EQ(rig.monitor.threshold_cdbm(), -6000);
  EXPECT_EQ(rig.monitor.clear_cdbm(), -5800);
  EXPECT_EQ(rig.monitor.config().hold_ms, 1000u);
  // The new margin moves the lowest accepted plan level.
  EXPECT_EQ(rig.monitor.set_expected(-10499), hal::Status::ok);
  EXPECT_EQ(rig.monitor.set_expected(-10500), hal::Status::out_of_range);
}

TEST(RslMonitorConfig, RunTimeChangesTakeEffectAndRestartTheHold) {
  Rig rig;
  rig.run(code_for(-4100), 50);
  // Below a raised plan: the hold runs ...
  ASSERT_EQ(rig.monitor.set_expected(-3500), hal::Status::ok);  // threshold -3800
  EXPECT_FALSE(rig.run(code_for(-4100), 150).has_value());
  // ... and restarts on a change: another full hold from here.
  ASSERT_EQ(rig.monitor.set_thresholds(300, 100, 2000), hal::Status::ok);
  const uint32_t changed = rig.ticks;
  const auto raised = rig.run(code_for(-4100), 300);
  ASSERT_TRUE(raised.has_value());
  EXPECT_EQ(*raised - changed, kHoldTicks);
  // A shorter hold takes effect: lower the plan (clears), raise it again.
  ASSERT_EQ(rig.monitor.set_expected(-4000), hal::Status::ok);
  rig.fresh(code_for(-4100));
  EXPECT_FALSE(rig.monitor.alarm());
  ASSERT_EQ(rig.monitor.set_thresholds(300, 100, 500), hal::Status::ok);
  ASSERT_EQ(rig.monitor.set_expected(-3500), hal::Status::ok);
  const uint32_t again = rig.ticks;
  const auto raised_fast = rig.run(code_for(-4100), 100);
  ASSERT_TRUE(raised_fast.has_value());
  EXPECT_EQ(*raised_fast - again, 50u);
}

// ---- Averaging and readings -------------------------------------------------------

TEST(RslMonitorAverage, MeanOfNewSamplesSinceStart) {
  Rig rig;
  rig.run(code_for(-6000), 10);
  rig.monitor.start_average();
  EXPECT_EQ(rig.monitor.average_count(), 0u);
  EXPECT_EQ(rig.monitor.average_cdbm(), 0);
  const std::array<uint16_t, 5> codes = {1800, 1801, 1805, 1790, 1799};
  double sum = 0.0;
  for (uint16_t code : codes) {
    rig.fresh(code);
    rig.repeat(4000);  // not new: not averaged
    sum += rsl_cdbm_from_code(code);
  }
  EXPECT_EQ(rig.monitor.average_count(), 5u);
  EXPECT_EQ(rig.monitor.average_rail_count(), 0u);
  EXPECT_EQ(rig.monitor.average_cdbm(), static_cast<int32_t>(std::lround(sum / 5.0)));
  // Rails enter with their bound and are counted.
  rig.fresh(0);
  rig.fresh(4095);
  sum += -11000 + -1000;
  EXPECT_EQ(rig.monitor.average_count(), 7u);
  EXPECT_EQ(rig.monitor.average_rail_count(), 2u);
  EXPECT_EQ(rig.monitor.average_cdbm(), static_cast<int32_t>(std::lround(sum / 7.0)));
  rig.monitor.start_average();
  EXPECT_EQ(rig.monitor.average_count(), 0u);
  EXPECT_EQ(rig.monitor.average_rail_count(), 0u);
  rig.fresh(2048);
  EXPECT_EQ(rig.monitor.average_cdbm(), -5999);
}

TEST(RslMonitorAverage, LongAverageMatchesDouble) {
  Rig rig;
  NoisyOdu odu(99);
  rig.monitor.start_average();
  double sum = 0.0;
  for (int i = 0; i < 30'000; ++i) {
    const uint16_t code = odu.code(-3354.0);
    rig.fresh(code);
    sum += rsl_cdbm_from_code(code);
  }
  EXPECT_EQ(rig.monitor.average_count(), 30'000u);
  EXPECT_LE(std::abs(rig.monitor.average_cdbm() - sum / 30'000.0), 0.5);
}

TEST(RslMonitorReadings, QueueHoldsTheLatestNewSamplesInOrder) {
  Rig rig;
  RslReading r{};
  EXPECT_FALSE(rig.monitor.pop_reading(r));
  rig.fresh(2000);
  rig.repeat(2000);
  rig.fresh(0);
  rig.fresh(4095);
  ASSERT_EQ(rig.monitor.readings_pending(), 3u);
  ASSERT_TRUE(rig.monitor.pop_reading(r));
  EXPECT_EQ(r.seq, 1u);
  EXPECT_EQ(r.cdbm, rsl_cdbm_from_code(2000));
  EXPECT_EQ(r.status, RslStatus::ok);
  ASSERT_TRUE(rig.monitor.pop_reading(r));
  EXPECT_EQ(r.seq, 2u);
  EXPECT_EQ(r.status, RslStatus::rail_low);
  ASSERT_TRUE(rig.monitor.pop_reading(r));
  EXPECT_EQ(r.seq, 3u);
  EXPECT_EQ(r.cdbm, -1000);
  EXPECT_EQ(r.status, RslStatus::rail_high);
  const RslReading before = r;
  EXPECT_FALSE(rig.monitor.pop_reading(r));
  EXPECT_EQ(r.seq, before.seq);

  // Overflow keeps the newest kReadingQueueSize, oldest first.
  for (uint16_t i = 0; i < 40; ++i) rig.fresh(static_cast<uint16_t>(1000 + i));
  ASSERT_EQ(rig.monitor.readings_pending(), RslMonitor::kReadingQueueSize);
  uint32_t expected_seq = rig.seq - static_cast<uint32_t>(RslMonitor::kReadingQueueSize) + 1;
  while (rig.monitor.pop_reading(r)) {
    EXPECT_EQ(r.seq, expected_seq);
    EXPECT_EQ(r.cdbm, rsl_cdbm_from_code(static_cast<uint16_t>(1000 + (expected_seq - 4))));
    ++expected_seq;
  }
  EXPECT_EQ(expected_seq, rig.seq + 1);
  EXPECT_EQ(rig.monitor.readings_pending(), 0u);
}

}  // namespace
