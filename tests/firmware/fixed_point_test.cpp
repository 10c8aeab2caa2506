// fixed_point.hpp against references: double precision for the Fixed<F>
// operators (asserting the documented 0.5 LSB bounds and saturation), exact
// 128-bit integers for the wide helpers (asserting bit-exact rounding).
#include "aa/fw/fixed_point.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <type_traits>
#include <vector>

namespace {

using aa::fw::Fixed;
using aa::fw::kInt32Max;
using aa::fw::kInt32Min;
using aa::fw::kInt64Max;
using aa::fw::kInt64Min;

__extension__ using int128 = __int128;

constexpr int kRandomCases = 100'000;
// Slack for the double reference's own rounding (relative 2^-53 of values
// that stay below 2^15 when in range): far below any rounding step of ours.
constexpr double kRefSlackLsb = 1e-6;

template <int F>
double value(Fixed<F> x) {
  return std::ldexp(static_cast<double>(x.raw()), -F);
}

// Random raw values with log-uniform magnitude, so that products and
// quotients land both inside the range and beyond it.
class RawSource {
 public:
  explicit RawSource(uint32_t seed) : rng_(seed) {}
  int32_t next() {
    const auto bits = static_cast<int32_t>(static_cast<uint32_t>(rng_()));
    return bits >> (rng_() % 32);
  }
  int64_t next64() {
    const auto bits = static_cast<int64_t>((static_cast<uint64_t>(rng_()) << 32) | rng_());
    return bits >> (rng_() % 64);
  }

 private:
  std::mt19937 rng_;
};

template <int F>
std::vector<int32_t> edge_raws() {
  std::vector<int32_t> raws = {kInt32Min, kInt32Min + 1, -1, 0, 1, kInt32Max - 1, kInt32Max, 3, -3};
  if constexpr (F < 31) {
    raws.push_back(int32_t{1} << F);  // +-1.0
    raws.push_back(-(int32_t{1} << F));
  }
  if constexpr (F > 0) {
    raws.push_back(int32_t{1} << (F - 1));  // +-0.5
    raws.push_back(-(int32_t{1} << (F - 1)));
  }
  return raws;
}

// got must be the reference rounded to nearest (|error| <= 0.5 LSB), or
// saturated when the reference is outside the range of Fixed<F>.
template <int F>
testing::AssertionResult near_or_saturated(Fixed<F> got, double ref) {
  const double max = value(Fixed<F>::max());
  const double min = value(Fixed<F>::min());
  if (ref >= max) {
    if (got == Fixed<F>::max()) return testing::AssertionSuccess();
    return testing::AssertionFailure() << "expected max for ref " << ref << ", got raw " << got.raw();
  }
  if (ref <= min) {
    if (got == Fixed<F>::min()) return testing::AssertionSuccess();
    return testing::AssertionFailure() << "expected min for ref " << ref << ", got raw " << got.raw();
  }
  const double error_lsb = std::abs(value(got) - ref) * std::ldexp(1.0, F);
  if (error_lsb <= 0.5 + kRefSlackLsb) return testing::AssertionSuccess();
  return testing::AssertionFailure() << "error " << error_lsb << " LSB for ref " << ref << ", got raw "
                                     << got.raw();
}

template <typename T>
class FixedTest : public testing::Test {};
using Formats = testing::Types<std::integral_constant<int, 0>, std::integral_constant<int, 16>,
                               std::integral_constant<int, 30>, std::integral_constant<int, 31>>;
TYPED_TEST_SUITE(FixedTest, Formats);

// Runs check(a, b) on all pairs of edge values and on kRandomCases random pairs.
template <int F, typename Check>
void for_operand_pairs(uint32_t seed, Check check) {
  const auto edges = edge_raws<F>();
  for (const int32_t a : edges) {
    for (const int32_t b : edges) check(Fixed<F>::from_raw(a), Fixed<F>::from_raw(b));
  }
  RawSource source(seed);
  for (int i = 0; i < kRandomCases; ++i) check(Fixed<F>::from_raw(source.next()), Fixed<F>::from_raw(source.next()));
}

TYPED_TEST(FixedTest, AddSubNegAreExactOrSaturated) {
  constexpr int F = TypeParam::value;
  for_operand_pairs<F>(1, [](Fixed<F> a, Fixed<F> b) {
    ASSERT_TRUE(near_or_saturated(a + b, value(a) + value(b)));
    ASSERT_TRUE(near_or_saturated(a - b, value(a) - value(b)));
    ASSERT_TRUE(near_or_saturated(-a, -value(a)));
    // Exact: the sum of two doubles with 32 significant bits each is exact.
    if (value(a) + value(b) < value(Fixed<F>::max()) && value(a) + value(b) > value(Fixed<F>::min())) {
      ASSERT_EQ(value(a + b), value(a) + value(b));
    }
  });
  EXPECT_EQ(-Fixed<F>::min(), Fixed<F>::max());
  EXPECT_EQ(Fixed<F>::min() - Fixed<F>::from_raw(1), Fixed<F>::min());
  EXPECT_EQ(Fixed<F>::max() + Fixed<F>::from_raw(1), Fixed<F>::max());
}

TYPED_TEST(FixedTest, MulIsWithinHalfLsbOrSaturated) {
  constexpr int F = TypeParam::value;
  for_operand_pairs<F>(2, [](Fixed<F> a, Fixed<F> b) {
    ASSERT_TRUE(near_or_saturated(a * b, value(a) * value(b))) << a.raw() << " * " << b.raw();
  });
  // Two Q16.16 near the limits: the 64-bit product must not overflow.
  EXPECT_EQ(Fixed<F>::min() * Fixed<F>::min(), Fixed<F>::max());
}

TYPED_TEST(FixedTest, DivIsWithinHalfLsbOrSaturated) {
  constexpr int F = TypeParam::value;
  for_operand_pairs<F>(3, [](Fixed<F> a, Fixed<F> b) {
    if (b.raw() == 0) return;
    ASSERT_TRUE(near_or_saturated(a / b, value(a) / value(b))) << a.raw() << " / " << b.raw();
  });
  // Division by zero: +max for positive, min for negative, 0 for 0.
  for (const int32_t a : edge_raws<F>()) {
    const Fixed<F> q = Fixed<F>::from_raw(a) / Fixed<F>{};
    EXPECT_EQ(q, a > 0 ? Fixed<F>::max() : a < 0 ? Fixed<F>::min() : Fixed<F>{}) << a;
  }
  EXPECT_EQ(Fixed<F>::min() / Fixed<F>::from_raw(-1), Fixed<F>::max());
}

TYPED_TEST(FixedTest, ShiftsAreExactOrRoundedOrSaturated) {
  constexpr int F = TypeParam::value;
  RawSource source(4);
  auto raws = edge_raws<F>();
  for (int i = 0; i < kRandomCases; ++i) raws.push_back(source.next());
  for (const int32_t raw : raws) {
    const auto a = Fixed<F>::from_raw(raw);
    for (const int n : {0, 1, 5, 16, 31, 32, 40}) {
      ASSERT_TRUE(near_or_saturated(a << n, std::ldexp(value(a), n))) << a.raw() << " << " << n;
      ASSERT_TRUE(near_or_saturated(a >> n, std::ldexp(value(a), -n))) << a.raw() << " >> " << n;
    }
  }
}

TYPED_TEST(FixedTest, IntegerConversions) {
  constexpr int F = TypeParam::value;
  RawSource source(5);
  for (int i = 0; i < kRandomCases; ++i) {
    const int32_t n = source.next();
    ASSERT_TRUE(near_or_saturated(Fixed<F>::from_int(n), static_cast<double>(n)));
    const auto x = Fixed<F>::from_raw(source.next());
    // Nearest integer, ties toward +infinity.
    ASSERT_EQ(x.to_int(), static_cast<int32_t>(std::floor(value(x) + 0.5))) << x.raw();
    const int32_t den = source.next();
    if (den != 0) {
      ASSERT_TRUE(near_or_saturated(Fixed<F>::from_ratio(n, den), static_cast<double>(n) / den)) << n << "/" << den;
    }
  }
  EXPECT_EQ(Fixed<F>::from_int(kInt32Min), Fixed<F>::min());
  EXPECT_EQ(Fixed<F>::from_ratio(7, 0), Fixed<F>::max());
  EXPECT_EQ(Fixed<F>::from_ratio(-7, 0), Fixed<F>::min());
  EXPECT_EQ(Fixed<F>::from_ratio(0, 0), Fixed<F>{});
}

TEST(FixedRounding, TiesFollowTheDocumentedRule) {
  using aa::fw::Q16_16;
  constexpr int32_t kHalf = 1 << 15;
  // Multiplies and shifts: ties toward +infinity.
  EXPECT_EQ((Q16_16::from_raw(1) * Q16_16::from_raw(kHalf)).raw(), 1);
  EXPECT_EQ((Q16_16::from_raw(-1) * Q16_16::from_raw(kHalf)).raw(), 0);
  EXPECT_EQ((Q16_16::from_raw(-3) >> 1).raw(), -1);
  EXPECT_EQ(Q16_16::from_raw(-kHalf * 5).to_int(), -2);  // -2.5
  EXPECT_EQ(Q16_16::from_raw(kHalf * 5).to_int(), 3);    // 2.5
  // Divisions: ties away from zero.
  EXPECT_EQ((Q16_16::from_raw(1) / Q16_16::from_int(2)).raw(), 1);
  EXPECT_EQ((Q16_16::from_raw(-1) / Q16_16::from_int(2)).raw(), -1);
  EXPECT_EQ(Q16_16::from_ratio(-5, 2 << 16).raw(), -3);
}

TEST(FixedConstexpr, OperatorsAreConstantExpressions) {
  using aa::fw::Q16_16;
  constexpr Q16_16 k = Q16_16::from_ratio(1500, 1000) * Q16_16::from_int(4) - Q16_16::from_int(1);
  static_assert(k == Q16_16::from_int(5));
  static_assert((Q16_16::from_int(10) / Q16_16::from_int(4)).raw() == 0x28000);
  EXPECT_EQ(k.to_int(), 5);
}

// ---- Wide helpers: exact 128-bit references ---------------------------------

int64_t sat64(int128 v) {
  return v > kInt64Max ? kInt64Max : v < kInt64Min ? kInt64Min : static_cast<int64_t>(v);
}
// round(v / 2^s), ties toward +infinity.
int128 round_half_up(int128 v, int s) { return s == 0 ? v : (v + (int128{1} << (s - 1))) >> s; }

std::vector<int64_t> edge_raws64() {
  return {kInt64Min, kInt64Min + 1, -(int64_t{1} << 32), -1, 0, 1, int64_t{1} << 32, kInt64Max - 1, kInt64Max,
          int64_t{0xFFFF'FFFF}, -int64_t{0xFFFF'FFFF}};
}

TEST(WideHelpers, RshiftRoundIsExact) {
  RawSource source(6);
  auto edges = edge_raws64();
  for (int i = 0; i < kRandomCases; ++i) edges.push_back(source.next64());
  for (const int64_t v : edges) {
    for (int s = 0; s <= 63; ++s) ASSERT_EQ(aa::fw::rshift_round(v, s), sat64(round_half_up(v, s))) << v << " " << s;
    ASSERT_EQ(aa::fw::rshift_round(v, 64), 0);
    ASSERT_EQ(aa::fw::rshift_round(v, -3), v);
  }
}

template <int Shift>
void check_mul_wide(int64_t a, int32_t b) {
  ASSERT_EQ(aa::fw::sat_mul_wide<Shift>(a, b), sat64(round_half_up(int128{a} * b, Shift)))
      << a << " * " << b << " >> " << Shift;
  // The image's form (two 32 x 64 partial products) gives the same value.
  ASSERT_EQ(aa::fw::sat_mul_wide_portable<Shift>(a, b), aa::fw::sat_mul_wide<Shift>(a, b))
      << a << " * " << b << " >> " << Shift;
}

TEST(WideHelpers, SatMulWideIsExactlyRoundedAndSaturated) {
  RawSource source(7);
  const auto edges64 = edge_raws64();
  const auto edges32 = edge_raws<16>();
  auto check_all = [](int64_t a, int32_t b) {
    check_mul_wide<0>(a, b);
    check_mul_wide<1>(a, b);
    check_mul_wide<16>(a, b);
    check_mul_wide<31>(a, b);
    check_mul_wide<32>(a, b);
  };
  for (const int64_t a : edges64) {
    for (const int32_t b : edges32) check_all(a, b);
  }
  for (int i = 0; i < kRandomCases; ++i) check_all(source.next64(), source.next());
}

TEST(WideHelpers, SatDivShiftedIsExactlyRoundedAndSaturated) {
  RawSource source(8);
  auto reference = [](int64_t num, int64_t den, int s) -> int64_t {
    if (den == 0) return num > 0 ? kInt64Max : num < 0 ? kInt64Min : 0;
    const bool negative = (num < 0) != (den < 0);
    const int128 n = num < 0 ? -int128{num} : int128{num};
    const int128 d = den < 0 ? -int128{den} : int128{den};
    const int128 q = (2 * (n << s) + d) / (2 * d);  // magnitude, ties away from zero; s <= 62 fits
    return sat64(negative ? -q : q);
  };
  auto edges = edge_raws64();
  for (int i = 0; i < 1000; ++i) edges.push_back(source.next64());
  for (const int64_t num : edges) {
    for (const int64_t den : edges) {
      for (const int s : {0, 1, 16, 31, 32, 62}) {
        ASSERT_EQ(aa::fw::sat_div_shifted(num, den, s), reference(num, den, s)) << num << "/" << den << " << " << s;
      }
    }
  }
  // Coefficient-style ratios of small integers, every shift.
  for (int i = 0; i < kRandomCases; ++i) {
    const int64_t num = source.next() >> 8;
    const int64_t den = source.next() >> 8;
    const int s = static_cast<int>(static_cast<uint32_t>(i) % 63);
    ASSERT_EQ(aa::fw::sat_div_shifted(num, den, s), reference(num, den, s)) << num << "/" << den << " << " << s;
  }
}

// sat_add64() and sat_sub64(): the exact sum and difference, saturated.
TEST(WideHelpers, SatAddSub64AreExactOrSaturated) {
  RawSource source(11);
  auto values = edge_raws64();
  for (int i = 0; i < 2000; ++i) values.push_back(source.next64());
  for (const int64_t a : values) {
    for (const int64_t b : values) {
      ASSERT_EQ(aa::fw::sat_add64(a, b), sat64(int128{a} + b)) << a << " + " << b;
      ASSERT_EQ(aa::fw::sat_sub64(a, b), sat64(int128{a} - b)) << a << " - " << b;
    }
  }
}

// The observer's model voltage term: a Q16.16 value made wide and multiplied
// back down by 16 bits is the plain product (AxisServo::applied() uses that).
TEST(WideHelpers, SatMulWideOfAWideQ16IsThePlainProduct) {
  RawSource source(12);
  const auto edges = edge_raws<16>();
  for (const int32_t x : edges) {
    for (const int32_t b : edges) {
      ASSERT_EQ(aa::fw::sat_mul_wide<16>(aa::fw::to_wide(aa::fw::Q16_16::from_raw(x)), b), int64_t{x} * b) << x << " " << b;
    }
  }
  for (int i = 0; i < kRandomCases; ++i) {
    const int32_t x = source.next();
    const int32_t b = source.next();
    ASSERT_EQ(aa::fw::sat_mul_wide<16>(aa::fw::to_wide(aa::fw::Q16_16::from_raw(x)), b), int64_t{x} * b) << x << " " << b;
  }
}

// div_round_u32() is sat_div_shifted(num, den, 0) for every den > 0, in
// both of its paths (|num| below 2^32 or not).
TEST(WideHelpers, DivRoundU32IsSatDivShiftedByAPositiveDenominator) {
  RawSource source(10);
  auto nums = edge_raws64();
  for (const int64_t v : {int64_t{1} << 32, (int64_t{1} << 32) - 1, -(int64_t{1} << 32), -(int64_t{1} << 32) + 1,
                          int64_t{499}, int64_t{500}, int64_t{501}, int64_t{-500}, int64_t{-1500}}) {
    nums.push_back(v);
  }
  for (int i = 0; i < 1000; ++i) nums.push_back(source.next64());
  std::vector<uint32_t> dens = {1, 2, 3, 7, 100, 999, 1000, 1001, 10000, 65535, 65536, 0x7FFFFFFFu, 0x80000000u,
                                0xFFFFFFFEu, 0xFFFFFFFFu};
  for (int i = 0; i < 100; ++i) dens.push_back(static_cast<uint32_t>(source.next()) | 1u);
  for (const int64_t num : nums) {
    for (const uint32_t den : dens) {
      ASSERT_EQ(aa::fw::div_round_u32(num, den), aa::fw::sat_div_shifted(num, den, 0)) << num << " / " << den;
    }
  }
  for (int i = 0; i < kRandomCases; ++i) {
    const int64_t num = source.next64() >> (static_cast<uint32_t>(i) % 40);
    const auto den = static_cast<uint32_t>(source.next()) >> (static_cast<uint32_t>(i) % 31);
    if (den == 0) continue;
    ASSERT_EQ(aa::fw::div_round_u32(num, den), aa::fw::sat_div_shifted(num, den, 0)) << num << " / " << den;
  }
}

TEST(WideHelpers, WideConversions) {
  using aa::fw::Q16_16;
  RawSource source(9);
  for (int i = 0; i < kRandomCases; ++i) {
    const auto x = Q16_16::from_raw(source.next());
    ASSERT_EQ(aa::fw::from_wide<16>(aa::fw::to_wide(x)), x);
    const int64_t w = source.next64();
    ASSERT_TRUE(near_or_saturated(aa::fw::from_wide<16>(w), std::ldexp(static_cast<double>(w), -32)));
    ASSERT_EQ(aa::fw::from_wide<16>(aa::fw::clamp_wide<16>(w)), aa::fw::from_wide<16>(w));
  }
}


// div_trunc() is the built-in quotient in both of its paths (both operands
// in 32 bits, or not): edges, and 10^6 operands spread over all magnitudes.
TEST(DivTrunc, IsTheBuiltInQuotient) {
  const int64_t edges[] = {kInt64Min, kInt64Min + 1, kInt64Max, int64_t{kInt32Min} - 1, kInt32Min, kInt32Min + 1,
                           kInt32Max, int64_t{kInt32Max} + 1, int64_t{1} << 32, (int64_t{1} << 32) - 1, -1, 0, 1,
                           2, 3, 65535, 65536, 65537, -65536, 999900, 0x7FFF0000, -0x7FFF0001};
  for (const int64_t a : edges) {
    for (const int64_t b : edges) {
      if (b == 0 || (a == kInt64Min && b == -1)) continue;
      ASSERT_EQ(aa::fw::div_trunc(a, b), a / b) << a << " / " << b;
    }
  }
  uint64_t state = 7;
  const auto next = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return state;
  };
  for (int i = 0; i < 1000000; ++i) {
    const int64_t a = static_cast<int64_t>(next()) >> (next() % 64);
    int64_t b = static_cast<int64_t>(next()) >> (next() % 64);
    if (b == 0 || (a == kInt64Min && b == -1)) continue;
    ASSERT_EQ(aa::fw::div_trunc(a, b), a / b) << a << " / " << b;
  }
}

}  // namespace
