#pragma once
#include <bit>
#include <cstdint>
#include <limits>

namespace aa::fw {

namespace detail {
// Digit by digit (two bits of x per root bit), in words of U: the first
// digit comes from the leading zeros instead of a search.
template <typename U>
constexpr U isqrt_words(U x) {
  U root = 0;
  U bit = U{1} << ((std::numeric_limits<U>::digits - 1 - std::countl_zero(x)) & ~1);  // the highest power of 4 <= x
  while (bit != 0) {
    if (x >= root + bit) {
      x -= root + bit;
      root = (root >> 1) + bit;
    } else {
      root >>= 1;
    }
    bit >>= 2;
  }
  return root;
}
}  // namespace detail

// floor(sqrt(x)), exact for every uint64_t, bit by bit (no division, no
// floating point). A value below 2^32 (the noise variances, the usual case)
// takes the same method on 32-bit words: the same result, at a third of the
// cost on a 32-bit core (one register per word, no carries).
constexpr uint64_t isqrt(uint64_t x) {
  if (x == 0) return 0;
  if (x <= UINT32_MAX) return detail::isqrt_words(static_cast<uint32_t>(x));
  return detail::isqrt_words(x);
}

}  // namespace aa::fw
