#pragma once
// Saturating fixed-point arithmetic for the firmware (integer only, no heap).
//
// Formats
//   Fixed<F>  signed 32-bit two's complement with F fractional bits:
//             value = raw / 2^F, LSB = 2^-F, range [-2^(31-F), 2^(31-F) - 2^-F].
//             Q16_16 = Fixed<16> (signals, gains), Q1_31 = Fixed<31> (coefficients
//             in [-1, 1), CMSIS "q31").
//   wide      plain int64_t with 32 fractional bits ("Q31.32"). Filter and
//             integrator states and small coefficients use it: a rounding in the
//             wide format costs at most 2^-33, i.e. 2^-17 of a Q16.16 LSB, so
//             errors that a recursion accumulates stay far below the output LSB.
//
// Rounding
//   Every operation that drops bits rounds to nearest, so a single operation
//   has |error| <= 0.5 LSB of its result format. Shifts and multiplies break
//   ties toward +infinity (add half an LSB, then floor, like the Cortex-M
//   SMMULR instruction); divisions break ties away from zero.
//
// Overflow
//   Every operation saturates to the range of its result type. None wraps and
//   none has undefined behaviour, for any input (INT32_MIN and INT64_MIN
//   included). Right shifts of negative values rely on C++20 arithmetic shift.
#include <algorithm>
#include <cstdint>
#include <limits>

namespace aa::fw {

inline constexpr int32_t kInt32Max = std::numeric_limits<int32_t>::max();
inline constexpr int32_t kInt32Min = std::numeric_limits<int32_t>::min();
inline constexpr int64_t kInt64Max = std::numeric_limits<int64_t>::max();
inline constexpr int64_t kInt64Min = std::numeric_limits<int64_t>::min();

// 1 on hosts with a 128-bit integer type (the simulator and the tests): a
// few helpers below take faster forms there, with the same values (ctest
// firmware.WideHelpers.*); the Cortex-M4 image keeps the portable ones.
#if defined(__SIZEOF_INT128__)
#define AA_FW_HOST_ARITHMETIC 1
#else
#define AA_FW_HOST_ARITHMETIC 0
#endif

// ---- Integer helpers -------------------------------------------------------

// value clamped to [INT32_MIN, INT32_MAX].
constexpr int32_t sat_i32(int64_t value) {
  return static_cast<int32_t>(std::clamp<int64_t>(value, kInt32Min, kInt32Max));
}

// a + b, a - b on int64, saturated to [INT64_MIN, INT64_MAX]; exact otherwise.
// On 64-bit hosts (the simulator, issue 14) by the compiler's checked
// arithmetic: the sum overflows only upwards for b > 0 and downwards for b <
// 0 (the difference: the other way round), so the overflow flag and b's sign
// give the saturated value, an add and a branch. The image keeps the
// compares it was sized and timed with (the checked form, inlined at -Os,
// cost it 0.9 KB of flash).
#if AA_FW_HOST_ARITHMETIC
constexpr int64_t sat_add64(int64_t a, int64_t b) {
  int64_t sum = 0;
  if (__builtin_add_overflow(a, b, &sum)) return b > 0 ? kInt64Max : kInt64Min;
  return sum;
}
constexpr int64_t sat_sub64(int64_t a, int64_t b) {
  int64_t difference = 0;
  if (__builtin_sub_overflow(a, b, &difference)) return b < 0 ? kInt64Max : kInt64Min;
  return difference;
}
#else
constexpr int64_t sat_add64(int64_t a, int64_t b) {
  if (b > 0 && a > kInt64Max - b) return kInt64Max;
  if (b < 0 && a < kInt64Min - b) return kInt64Min;
  return a + b;
}
constexpr int64_t sat_sub64(int64_t a, int64_t b) {
  if (b < 0 && a > kInt64Max + b) return kInt64Max;
  if (b > 0 && a < kInt64Min + b) return kInt64Min;
  return a - b;
}
#endif

// a + b, a - b, -a on int32 (any Q format, same for both operands), computed
// in int64 and saturated to int32: exact unless saturated. sat_neg(INT32_MIN)
// is INT32_MAX.
constexpr int32_t sat_add(int32_t a, int32_t b) { return sat_i32(int64_t{a} + b); }

// Counters and timers that stop at the top instead of wrapping.
constexpr uint32_t sat_inc(uint32_t value) {
  return value == std::numeric_limits<uint32_t>::max() ? value : value + 1u;
}
constexpr uint32_t sat_add_u32(uint32_t a, uint32_t b) {
  return b > std::numeric_limits<uint32_t>::max() - a ? std::numeric_limits<uint32_t>::max() : a + b;
}
constexpr int32_t sat_sub(int32_t a, int32_t b) { return sat_i32(int64_t{a} - b); }
constexpr int32_t sat_neg(int32_t a) { return sat_i32(-int64_t{a}); }
// |a| on int32 (any Q format), saturated: abs32(INT32_MIN) is INT32_MAX.
constexpr int32_t abs32(int32_t a) { return a < 0 ? sat_neg(a) : a; }

// round(value / 2^shift), ties toward +infinity; |error| <= 0.5. Never
// overflows (the rounding bit is added after the shift). shift <= 0 returns
// value unchanged; shift >= 64 returns 0, which is the rounded exact result.
constexpr int64_t rshift_round(int64_t value, int shift) {
  if (shift <= 0) return value;
  if (shift >= 64) return 0;
  return (value >> shift) + ((value >> (shift - 1)) & 1);
}

// value * 2^shift saturated to int32; exact unless saturated. shift <= 0
// returns value unchanged.
constexpr int32_t sat_shl(int32_t value, int shift) {
  if (shift <= 0 || value == 0) return value;
  if (shift >= 32) return value > 0 ? kInt32Max : kInt32Min;
  return sat_i32(int64_t{value} * (int64_t{1} << shift));  // |.| <= 2^62
}

// a / b truncated toward zero, exactly as the built-in int64 division (b !=
// 0), in the 32-bit hardware division where both fit in (-2^31, 2^31): on
// the Cortex-M4 one SDIV of 2-12 cycles where an int64 division is a libgcc
// call (__aeabi_ldivmod) of 100 and more instructions.
constexpr int64_t div_trunc(int64_t a, int64_t b) {
  if (a > kInt32Min && a <= kInt32Max && b > kInt32Min && b <= kInt32Max) {
    return static_cast<int32_t>(a) / static_cast<int32_t>(b);
  }
  return a / b;
}

namespace detail {
constexpr uint64_t magnitude(int64_t v) {
  return v < 0 ? uint64_t{0} - static_cast<uint64_t>(v) : static_cast<uint64_t>(v);
}
}  // namespace detail

// round(num * 2^shift / den), ties away from zero, saturated to int64;
// |error| <= 0.5 unless saturated. The quotient is exact-rounded for any
// shift (long division on 64-bit magnitudes, no wider type needed), so this
// is the one place where coefficients are computed from integer ratios.
// den == 0: INT64_MAX for num > 0, INT64_MIN for num < 0, 0 for num == 0.
// Costs one 64-bit division where |num| 2^shift < 2^63 (counts_to_deg every
// tick), else one more iteration per shift bit (set-up code).
constexpr int64_t sat_div_shifted(int64_t num, int64_t den, int shift) {
  if (num == 0) return 0;
  if (den == 0) return num > 0 ? kInt64Max : kInt64Min;
  const bool negative = (num < 0) != (den < 0);
  const int64_t saturated = negative ? kInt64Min : kInt64Max;
  const uint64_t limit = detail::magnitude(saturated);  // 2^63 or 2^63 - 1
  const uint64_t d = detail::magnitude(den);
  const uint64_t n = detail::magnitude(num);
  uint64_t q = 0;
  uint64_t r = 0;
  if (shift >= 0 && shift < 63 && n < (uint64_t{1} << (63 - shift))) {
    // n 2^shift < 2^63: one division gives the quotient and remainder the
    // loop below builds bit by bit (and no step of it could saturate).
    q = (n << shift) / d;
    r = (n << shift) % d;
  } else {
    q = n / d;
    r = n % d;
    for (int i = 0; i < shift; ++i) {
      if (q > limit / 2) return saturated;
      q *= 2;
      r *= 2;  // r < d <= 2^63, no wrap
      if (r >= d) {
        r -= d;
        ++q;
      }
    }
  }
  if (r >= d - r) ++q;  // remainder >= d/2: round the magnitude up
  q = std::min(q, limit);
  return negative ? static_cast<int64_t>(uint64_t{0} - q) : static_cast<int64_t>(q);
}

// a * b / 2^F for two raw values with F fractional bits (F in [0, 31]): the
// 64-bit product (|.| <= 2^62, cannot overflow) rounded to nearest, |error| <=
// 0.5 LSB, saturated to int32.
template <int F>
constexpr int32_t sat_mul(int32_t a, int32_t b) {
  static_assert(F >= 0 && F <= 31, "F must be in [0, 31]");
  return sat_i32(rshift_round(int64_t{a} * b, F));
}

// a * 2^F / b for two raw values with F fractional bits (F in [0, 31]): 64-bit
// division, rounded to nearest (ties away from zero), |error| <= 0.5 LSB,
// saturated to int32. b == 0 gives INT32_MAX for a > 0, INT32_MIN for a < 0,
// 0 for a == 0.
template <int F>
constexpr int32_t sat_div(int32_t a, int32_t b) {
  static_assert(F >= 0 && F <= 31, "F must be in [0, 31]");
  return sat_i32(sat_div_shifted(int64_t{a} * (int64_t{1} << F), b, 0));  // |a 2^F| <= 2^62
}

// round(a * b / 2^Shift) for a wide (int64) and a 32-bit operand, ties toward
// +infinity, saturated to int64; |error| <= 0.5 unless saturated. The 96-bit
// product is formed from two 32x64 partial products (UMULL + SMLAL on a
// Cortex-M4), so no 128-bit type is needed. Typical uses:
//   wide coefficient (Q31.32) x Q16.16 signal  -> Q31.32 : Shift = 16
//   wide state (Q31.32)       x Q1.31 coefficient -> Q31.32 : Shift = 31
template <int Shift>
[[gnu::always_inline]] constexpr int64_t sat_mul_wide_portable(int64_t a, int32_t b) {
  static_assert(Shift >= 0 && Shift <= 32, "Shift must be in [0, 32]");
  constexpr int kUp = 32 - Shift;
  constexpr int64_t kLow32 = int64_t{0xFFFF'FFFF};
  const int64_t a_high = a >> 32;            // [-2^31, 2^31)
  const int64_t a_low = a & kLow32;          // [0, 2^32)
  const int64_t low_product = a_low * b;     // |.| < 2^63
  // a * b == high * 2^32 + low with low in [0, 2^32).
  const int64_t high = a_high * b + (low_product >> 32);
  const int64_t low = low_product & kLow32;
  if (high > (kInt64Max >> kUp)) return kInt64Max;
  if (high < (kInt64Min >> kUp)) return kInt64Min;
  // (low >> Shift) < 2^kUp, so the sum cannot overflow after the checks above.
  const int64_t floor_result = high * (int64_t{1} << kUp) + (low >> Shift);
  if constexpr (Shift == 0) {
    return floor_result;
  } else {
    return sat_add64(floor_result, (low >> (Shift - 1)) & 1);
  }
}

// The same value from one 64 x 64 -> 128-bit multiply on hosts that have it
// (the simulator: issue 14, the observer and the PID call this every tick;
// ctest firmware.WideHelpers.SatMulWideIsExactlyRoundedAndSaturated checks
// both forms against a 128-bit reference and each other).
// The image keeps the portable form: no 128-bit type there.
template <int Shift>
constexpr int64_t sat_mul_wide(int64_t a, int32_t b) {
#if AA_FW_HOST_ARITHMETIC
  static_assert(Shift >= 0 && Shift <= 32, "Shift must be in [0, 32]");
  if (a >= kInt32Min && a <= kInt32Max) {
    // |a b| <= 2^62: the product, and it rounded, fit 64 bits; nothing saturates.
    const int64_t small = a * int64_t{b};
    if constexpr (Shift == 0) {
      return small;
    } else {
      return (small >> Shift) + ((small >> (Shift - 1)) & 1);
    }
  }
  __extension__ using int128 = __int128;
  const int128 product = static_cast<int128>(a) * b;  // |.| <= 2^94
  int128 result = product >> Shift;                   // floor
  if constexpr (Shift > 0) result += (product >> (Shift - 1)) & 1;
  if (result > kInt64Max) return kInt64Max;
  if (result < kInt64Min) return kInt64Min;
  return static_cast<int64_t>(result);
#else
  return sat_mul_wide_portable<Shift>(a, b);
#endif
}

// round(num / den) for den > 0, ties away from zero: sat_div_shifted(num,
// den, 0) (which never saturates for a positive den) without its general
// cases; one 32-bit division where |num| < 2^32 (the observer's per-tick
// rates and steps at rest and at servo speeds).
constexpr int64_t div_round_u32(int64_t num, uint32_t den) {
  const uint64_t n = num < 0 ? uint64_t{0} - static_cast<uint64_t>(num) : static_cast<uint64_t>(num);
  uint64_t q = 0;
  uint64_t r = 0;
  if ((n >> 32) == 0) {
    q = static_cast<uint32_t>(n) / den;
    r = static_cast<uint32_t>(n) % den;
  } else {
    q = n / den;
    r = n % den;
  }
  if (r >= den - r) ++q;  // remainder >= den/2: round the magnitude up
  return num < 0 ? static_cast<int64_t>(uint64_t{0} - q) : static_cast<int64_t>(q);
}

// ---- Fixed<F> --------------------------------------------------------------

// Signed Q(31-F).F value in an int32. All operators saturate; the documented
// bound is for results inside the range.
//   a + b, a - b, -a : exact (-min() is max()).
//   a * b            : sat_mul<F>: |error| <= 0.5 LSB.
//   a / b            : sat_div<F>: |error| <= 0.5 LSB; a / 0 is max() for
//                      a > 0, min() for a < 0, 0 for a == 0.
//   a << n           : exact; a >> n: round to nearest, |error| <= 0.5 LSB.
template <int FracBits>
class Fixed {
  static_assert(FracBits >= 0 && FracBits <= 31, "Fixed stores 32 bits");

 public:
  static constexpr int kFracBits = FracBits;

  constexpr Fixed() = default;  // zero

  static constexpr Fixed from_raw(int32_t raw) {
    Fixed result;
    result.raw_ = raw;
    return result;
  }
  // value * 2^F, exact or saturated.
  static constexpr Fixed from_int(int32_t value) { return from_raw(sat_shl(value, FracBits)); }
  // num / den (e.g. milli-units: from_ratio(1500, 1000) == 1.5), |error| <=
  // 0.5 LSB, saturated; den == 0 gives max() / min() / 0 by the sign of num.
  static constexpr Fixed from_ratio(int64_t num, int64_t den) {
    return from_raw(sat_i32(sat_div_shifted(num, den, FracBits)));
  }
  static constexpr Fixed max() { return from_raw(kInt32Max); }
  static constexpr Fixed min() { return from_raw(kInt32Min); }

  constexpr int32_t raw() const { return raw_; }
  // Nearest integer, ties toward +infinity; |error| <= 0.5. Always in range.
  constexpr int32_t to_int() const { return static_cast<int32_t>(rshift_round(raw_, FracBits)); }

  friend constexpr Fixed operator+(Fixed a, Fixed b) { return from_raw(sat_add(a.raw_, b.raw_)); }
  friend constexpr Fixed operator-(Fixed a, Fixed b) { return from_raw(sat_sub(a.raw_, b.raw_)); }
  friend constexpr Fixed operator-(Fixed a) { return from_raw(sat_neg(a.raw_)); }
  friend constexpr Fixed abs(Fixed a) { return from_raw(abs32(a.raw_)); }
  friend constexpr Fixed operator*(Fixed a, Fixed b) { return from_raw(sat_mul<FracBits>(a.raw_, b.raw_)); }
  friend constexpr Fixed operator/(Fixed a, Fixed b) { return from_raw(sat_div<FracBits>(a.raw_, b.raw_)); }
  friend constexpr Fixed operator<<(Fixed a, int shift) { return from_raw(sat_shl(a.raw_, shift)); }
  friend constexpr Fixed operator>>(Fixed a, int shift) {
    return from_raw(static_cast<int32_t>(rshift_round(a.raw_, shift)));  // |.| shrinks: fits
  }
  constexpr Fixed& operator+=(Fixed b) { return *this = *this + b; }
  constexpr Fixed& operator-=(Fixed b) { return *this = *this - b; }
  constexpr Fixed& operator*=(Fixed b) { return *this = *this * b; }
  constexpr Fixed& operator/=(Fixed b) { return *this = *this / b; }

  friend constexpr bool operator==(Fixed a, Fixed b) = default;
  friend constexpr bool operator<(Fixed a, Fixed b) { return a.raw_ < b.raw_; }
  friend constexpr bool operator>(Fixed a, Fixed b) { return a.raw_ > b.raw_; }
  friend constexpr bool operator<=(Fixed a, Fixed b) { return a.raw_ <= b.raw_; }
  friend constexpr bool operator>=(Fixed a, Fixed b) { return a.raw_ >= b.raw_; }

 private:
  int32_t raw_ = 0;
};

using Q16_16 = Fixed<16>;
using Q1_31 = Fixed<31>;

// x in thousandths (deg -> mdeg, V -> mV), rounded to nearest: |x| < 2^15
// times 1000 stays inside int32.
constexpr int32_t to_milli(Q16_16 x) { return static_cast<int32_t>(rshift_round(int64_t{x.raw()} * 1000, 16)); }

// ---- Wide (Q31.32) conversions ---------------------------------------------

inline constexpr int kWideFracBits = 32;

// Exact: raw * 2^(32 - F).
template <int F>
constexpr int64_t to_wide(Fixed<F> x) {
  return int64_t{x.raw()} * (int64_t{1} << (kWideFracBits - F));
}
// Nearest Fixed<F> (ties toward +infinity), |error| <= 0.5 LSB, saturated.
template <int F>
constexpr Fixed<F> from_wide(int64_t wide) {
  return Fixed<F>::from_raw(sat_i32(rshift_round(wide, kWideFracBits - F)));
}
// wide clamped to the range of Fixed<F>, so that a state never holds more than
// its output can show (and from_wide<F> of it never saturates).
template <int F>
constexpr int64_t clamp_wide(int64_t wide) {
  return std::clamp(wide, to_wide(Fixed<F>::min()), to_wide(Fixed<F>::max()));
}

}  // namespace aa::fw
