#include "aa/plant/encoder.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <gtest/gtest.h>

#include "aa/plant/motor.hpp"

namespace aa::plant {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Motor angle in the middle of count n, away from either edge.
double mid_count_rad(const QuadratureEncoderModel& enc, double n) {
  return (n + 0.5) * enc.motor_rad_per_count();
}

TEST(QuadratureEncoderModel, DefaultResolutionAtEachLoad) {
  const QuadratureEncoderModel enc;
  EXPECT_EQ(enc.params().counts_per_rev, 65536);
  const double h = enc.load_deg_per_count(motor_constants(horizontal_defaults()).gear_ratio);
  const double v = enc.load_deg_per_count(motor_constants(vertical_defaults()).gear_ratio);
  EXPECT_NEAR(h, 360.0 / 65536 / 4, 1e-9);
  EXPECT_NEAR(v, 360.0 / 65536 * (100.0 / 70.0), 1e-9);
  EXPECT_LE(h, 0.05);
  EXPECT_LE(v, 0.05);
}

TEST(QuadratureEncoderModel, OneRevolutionIsCountsPerRev) {
  const QuadratureEncoderModel enc(EncoderParams{4000});
  EXPECT_EQ(enc.counts(0.0), 0);
  EXPECT_EQ(enc.counts(mid_count_rad(enc, 3999.0)), 3999);
  EXPECT_EQ(enc.counts(kTwoPi + 0.5 * enc.motor_rad_per_count()), 4000);
  EXPECT_EQ(enc.counts(10.0 * kTwoPi + 0.5 * enc.motor_rad_per_count()), 40000);
}

TEST(QuadratureEncoderModel, FloorsToTheCountNotRounds) {
  const QuadratureEncoderModel enc;
  const double step = enc.motor_rad_per_count();
  EXPECT_EQ(enc.counts(0.9 * step), 0);
  EXPECT_EQ(enc.counts(1.1 * step), 1);
  // Negative side: just below zero is already count -1.
  EXPECT_EQ(enc.counts(-0.1 * step), -1);
  EXPECT_EQ(enc.counts(-1.1 * step), -2);
}

TEST(QuadratureEncoderModel, SignFollowsTheMotorAngle) {
  const QuadratureEncoderModel enc;
  EXPECT_GT(enc.counts(0.3), 0);
  EXPECT_LT(enc.counts(-0.3), 0);
  EXPECT_EQ(enc.counts(mid_count_rad(enc, 777.0)), 777);
  EXPECT_EQ(enc.counts(mid_count_rad(enc, -778.0)), -778);
}

TEST(QuadratureEncoderModel, WrapsLikeA32BitCounterThrough2To31) {
  const QuadratureEncoderModel enc;
  constexpr double kMax = std::numeric_limits<int32_t>::max();
  EXPECT_EQ(enc.counts(mid_count_rad(enc, kMax)), std::numeric_limits<int32_t>::max());
  EXPECT_EQ(enc.counts(mid_count_rad(enc, kMax + 1.0)), std::numeric_limits<int32_t>::min());
  // The ends of int32 itself (read without the reduction) and one past them.
  EXPECT_EQ(enc.counts(mid_count_rad(enc, -kMax)), -std::numeric_limits<int32_t>::max());
  EXPECT_EQ(enc.counts(mid_count_rad(enc, -kMax - 1.0)), std::numeric_limits<int32_t>::min());
  EXPECT_EQ(enc.counts(mid_count_rad(enc, -kMax - 2.0)), std::numeric_limits<int32_t>::max());
  EXPECT_EQ(enc.counts(mid_count_rad(enc, 4294967296.0 + 5.0)), 5);
  EXPECT_EQ(enc.counts(mid_count_rad(enc, -4294967296.0 - 5.0)), -5);
  // Differences across the wrap, taken as the HAL says, stay right.
  for (double start : {kMax - 10.0, -kMax - 10.0, 3.0 * 4294967296.0 - 7.0}) {
    const int32_t a = enc.counts(mid_count_rad(enc, start));
    const int32_t b = enc.counts(mid_count_rad(enc, start + 25.0));
    EXPECT_EQ(static_cast<int32_t>(static_cast<uint32_t>(b) - static_cast<uint32_t>(a)), 25) << start;
  }
}

TEST(QuadratureEncoderModel, RejectsBadInput) {
  EXPECT_THROW(QuadratureEncoderModel(EncoderParams{0}), std::invalid_argument);
  const QuadratureEncoderModel enc;
  EXPECT_THROW((void)enc.counts(std::numeric_limits<double>::quiet_NaN()), std::domain_error);
  EXPECT_THROW((void)enc.counts(std::numeric_limits<double>::infinity()), std::domain_error);
}

}  // namespace
}  // namespace aa::plant
