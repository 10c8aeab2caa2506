#pragma once
#include <bit>
#include <cstdint>

namespace aa::fw {

// floor(sqrt(x)), exact for every uint64_t, bit by bit (no division, no
// floating point). A value below 2^32 (the noise variances, the usual case)
// takes the same digit-by-digit method on 32-bit words: the same result, at
// a third of the cost on a 32-bit core (one register per word, no carries);
// the first digit comes from the leading zeros instead of a search.
constexpr uint64_t isqrt(uint64_t x) {
  if (x == 0) return 0;
  if (x <= UINT32_MAX) {
    auto v = static_cast<uint32_t>(x);
    uint32_t root = 0;
    uint32_t bit = uint32_t{1} << ((31 - std::countl_zero(v)) & ~1);  // the highest power of 4 <= v
    while (bit != 0) {
      if (v >= root + bit) {
        v -= root + bit;
        root = (root >> 1) + bit;
      } else {
        root >>= 1;
      }
      bit >>= 2;
    }
    return root;
  }
  uint64_t root = 0;
  uint64_t bit = uint64_t{1} << ((63 - std::countl_zero(x)) & ~1);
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

}  // namespace aa::fw
