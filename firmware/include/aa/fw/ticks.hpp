#pragma once
// Durations in milliseconds to ticks of a task's clock, for every module
// that takes its times in ms and counts them in ticks.
#include <cstdint>
#include <limits>

namespace aa::fw {

// ceil(ms * tick_hz / 1000): rounded up, so every configured time is a
// minimum. The product is formed in 64 bits (it reaches 2^64 - 2^33 + 1 for
// two UINT32_MAX factors, and 999 more still fits), so no input wraps; a
// result beyond UINT32_MAX saturates to UINT32_MAX, a duration longer than any
// counter of ticks can reach.
constexpr uint32_t ms_to_ticks(uint32_t ms, uint32_t tick_hz) {
  const uint64_t ticks = (uint64_t{ms} * tick_hz + 999u) / 1000u;
  constexpr uint64_t kMax = std::numeric_limits<uint32_t>::max();
  return static_cast<uint32_t>(ticks > kMax ? kMax : ticks);
}

}  // namespace aa::fw
