#include "aa/plant/rsl_sensor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <vector>

namespace aa::plant {
namespace {

constexpr double kDt = 1e-3;  // [s] the simulator's 1 kHz step

// No noise, no quantisation: the lag, offset, clipping and timing alone.
RslSensorParams clean() {
  RslSensorParams p;
  p.noise_db_rms = 0.0;
  p.resolution_db = 0.0;
  return p;
}

// Runs until `count` new readings have been produced at a constant input.
std::vector<double> readings(RslSensorModel& s, double rsl_dbm, int count) {
  std::vector<double> out;
  uint32_t seq = s.sample().seq;
  while (static_cast<int>(out.size()) < count) {
    s.step(kDt, rsl_dbm);
    if (s.sample().seq != seq) {
      seq = s.sample().seq;
      out.push_back(s.measured_dbm());
    }
  }
  return out;
}

TEST(RslSensor, NoReadingBeforeTheFirstStep) {
  const RslSensorModel s(RslSensorParams{}, 1);
  EXPECT_EQ(s.sample().seq, 0u);
  EXPECT_DOUBLE_EQ(s.measured_dbm(), -100.0);
}

TEST(RslSensor, StartsSettledAtTheFirstLevel) {
  RslSensorModel s(clean(), 1);
  s.step(kDt, -47.0);
  EXPECT_EQ(s.sample().seq, 1u);
  EXPECT_DOUBLE_EQ(s.measured_dbm(), -47.0);
}

TEST(RslSensor, StepReaches63PercentAfterTau) {
  const RslSensorParams p = clean();
  RslSensorModel s(p, 1);
  for (int i = 0; i < 1000; ++i) s.step(kDt, -60.0);
  ASSERT_DOUBLE_EQ(s.measured_dbm(), -60.0);
  const double threshold_dbm = -60.0 + 10.0 * (1.0 - std::exp(-1.0));
  double t = 0.0;
  while (s.measured_dbm() < threshold_dbm - 1e-9) {
    s.step(kDt, -50.0);
    t += kDt;
    ASSERT_LT(t, 1.0);
  }
  EXPECT_GE(t, p.agc_tau_s - 1e-9);
  EXPECT_LE(t, p.agc_tau_s + 1.0 / p.update_hz + 1e-9);
  for (int i = 0; i < 250; ++i) s.step(kDt, -50.0);  // now > 5 tau after the step
  EXPECT_NEAR(s.measured_dbm(), -50.0, 0.07);
}

TEST(RslSensor, NoiseRmsMatchesTheSetting) {
  RslSensorParams p;
  p.noise_db_rms = 0.3;
  p.resolution_db = 0.01;  // fine enough not to add to the noise
  RslSensorModel s(p, 7);
  s.step(kDt, -60.0);
  const std::vector<double> r = readings(s, -60.0, 20000);
  double sum = 0.0;
  double sum_sq = 0.0;
  for (double x : r) {
    sum += x + 60.0;
    sum_sq += (x + 60.0) * (x + 60.0);
  }
  const double n = static_cast<double>(r.size());
  EXPECT_NEAR(sum / n, 0.0, 0.02);
  EXPECT_NEAR(std::sqrt(sum_sq / n), 0.3, 0.03);
}

TEST(RslSensor, ReadingHeldBetweenUpdates) {
  RslSensorModel s(RslSensorParams{}, 3);  // default noise: every update differs
  s.step(kDt, -60.0);
  for (int update = 0; update < 50; ++update) {
    const uint32_t seq = s.sample().seq;
    const double held = s.measured_dbm();
    for (int i = 0; i < 9; ++i) {
      s.step(kDt, -60.0);
      ASSERT_EQ(s.sample().seq, seq);
      ASSERT_EQ(s.measured_dbm(), held);
    }
    s.step(kDt, -60.0);
    ASSERT_EQ(s.sample().seq, seq + 1);
  }
}

TEST(RslSensor, QuantisedToTheResolution) {
  RslSensorParams p = clean();
  p.agc_tau_s = 0.0;
  p.resolution_db = 0.1;
  RslSensorModel s(p, 1);
  std::set<long> steps;
  double rsl_dbm = -60.0;
  s.step(kDt, rsl_dbm);
  while (rsl_dbm < -59.0) {
    rsl_dbm += 1e-4;
    s.step(kDt, rsl_dbm);
    const double q = s.measured_dbm() / 0.1;
    ASSERT_NEAR(q, std::round(q), 1e-9);
    // Within half a step of the input it was converted from (<= 10 ms ago).
    ASSERT_NEAR(s.measured_dbm(), rsl_dbm, 0.05 + 10.0 * 1e-4 + 1e-9);
    steps.insert(std::lround(q));
  }
  EXPECT_EQ(steps.size(), 11u);  // -60.0, -59.9, ..., -59.0
}

TEST(RslSensor, OffsetIsAdded) {
  RslSensorParams p = clean();
  p.offset_db = 3.0;
  RslSensorModel s(p, 1);
  s.step(kDt, -60.0);
  EXPECT_DOUBLE_EQ(s.measured_dbm(), -57.0);
}

TEST(RslSensor, ClipsAtTheDetectorRange) {
  RslSensorModel low(RslSensorParams{}, 1);
  low.step(kDt, -130.0);
  EXPECT_DOUBLE_EQ(low.measured_dbm(), -100.0);
  RslSensorModel high(RslSensorParams{}, 1);
  high.step(kDt, 0.0);
  EXPECT_DOUBLE_EQ(high.measured_dbm(), -10.0);
  EXPECT_EQ(high.sample().code, RslSensorModel::adc_code_from_dbm(-10.0));
}

TEST(RslSensor, SeqFollowsTheUpdateRate) {
  for (double update_hz : {100.0, 10.0, 2.0}) {
    RslSensorParams p;
    p.update_hz = update_hz;
    RslSensorModel s(p, 1);
    s.step(kDt, -60.0);
    const uint32_t first = s.sample().seq;
    for (int i = 0; i < 10000; ++i) s.step(kDt, -60.0);  // 10 s at 1 kHz
    EXPECT_EQ(s.sample().seq - first, static_cast<uint32_t>(10.0 * update_hz))
        << update_hz << " Hz";
  }
}

TEST(RslSensor, LongStepCountsEveryConversion) {
  RslSensorModel s(RslSensorParams{}, 1);
  s.step(kDt, -60.0);
  s.step(0.05, -60.0);  // five 10 ms periods
  EXPECT_EQ(s.sample().seq, 6u);
}

TEST(RslSensor, AdcMappingMatchesTheHal) {
  EXPECT_EQ(RslSensorModel::adc_code_from_dbm(-110.0), 0u);
  EXPECT_EQ(RslSensorModel::adc_code_from_dbm(-10.0), aa::hal::kRslAdcCodeMax);
  EXPECT_EQ(RslSensorModel::adc_code_from_dbm(-200.0), 0u);
  EXPECT_EQ(RslSensorModel::adc_code_from_dbm(5.0), aa::hal::kRslAdcCodeMax);
  EXPECT_DOUBLE_EQ(RslSensorModel::dbm_from_adc_code(0), -110.0);
  EXPECT_DOUBLE_EQ(RslSensorModel::dbm_from_adc_code(aa::hal::kRslAdcCodeMax), -10.0);
  // The header's integer formula, in cdBm.
  for (uint16_t code : {1, 409, 2047, 4000}) {
    const double cdbm =
        aa::hal::kRslAdcMinCdbm + code * aa::hal::kRslAdcSpanCdbm / aa::hal::kRslAdcCodeMax;
    EXPECT_NEAR(RslSensorModel::dbm_from_adc_code(code) * 100.0, cdbm, 1.0);
  }
}

TEST(RslSensor, AdcRoundTrip) {
  const double half_code_db = 0.5 * aa::hal::kRslAdcSpanCdbm / 100.0 / aa::hal::kRslAdcCodeMax;
  for (double dbm = -110.0; dbm <= -10.0; dbm += 0.0013) {
    const double back = RslSensorModel::dbm_from_adc_code(RslSensorModel::adc_code_from_dbm(dbm));
    ASSERT_LE(std::fabs(back - dbm), half_code_db + 1e-9) << dbm;
  }
  for (uint16_t code = 0; code <= aa::hal::kRslAdcCodeMax; ++code) {
    ASSERT_EQ(RslSensorModel::adc_code_from_dbm(RslSensorModel::dbm_from_adc_code(code)), code);
  }
}

TEST(RslSensor, SampleCarriesTheReadingAsAdcCode) {
  RslSensorModel s(RslSensorParams{}, 5);
  s.step(kDt, -45.0);
  for (int i = 0; i < 100; ++i) {
    s.step(kDt, -45.0);
    ASSERT_EQ(s.sample().code, RslSensorModel::adc_code_from_dbm(s.measured_dbm()));
  }
}

TEST(RslSensor, DeterministicForASeed) {
  RslSensorModel a(RslSensorParams{}, 42);
  RslSensorModel b(RslSensorParams{}, 42);
  RslSensorModel c(RslSensorParams{}, 43);
  a.step(kDt, -60.0);
  b.step(kDt, -60.0);
  c.step(kDt, -60.0);
  const std::vector<double> ra = readings(a, -60.0, 200);
  EXPECT_EQ(ra, readings(b, -60.0, 200));
  EXPECT_NE(ra, readings(c, -60.0, 200));
}

TEST(RslSensor, RejectsNonPhysicalParams) {
  RslSensorParams p;
  p.update_hz = 0.0;
  EXPECT_THROW(RslSensorModel(p, 1), std::invalid_argument);
  p = RslSensorParams{};
  p.min_dbm = p.max_dbm;
  EXPECT_THROW(RslSensorModel(p, 1), std::invalid_argument);
  p = RslSensorParams{};
  p.noise_db_rms = -0.1;
  EXPECT_THROW(RslSensorModel(p, 1), std::invalid_argument);
}

}  // namespace
}  // namespace aa::plant
