#include "aa/fw/align_profile.hpp"

#include <algorithm>

#include "aa/fw/fixed_point.hpp"

namespace aa::fw {

void LineProfile::begin(int32_t low_mdeg, int32_t high_mdeg) {
  level_.fill(kEmpty);
  low_mdeg_ = low_mdeg;
  span_mdeg_ = std::max<int32_t>(sat_i32(int64_t{high_mdeg} - low_mdeg), 1);
  any_ = false;
}

int32_t LineProfile::bin_of(int32_t x_mdeg) const {
  const int64_t bin = (int64_t{x_mdeg} - low_mdeg_) * kBins / span_mdeg_;
  return static_cast<int32_t>(std::clamp<int64_t>(bin, 0, kBins - 1));
}

int32_t LineProfile::bin_low_mdeg(int32_t bin) const {
  return sat_i32(low_mdeg_ + int64_t{bin} * span_mdeg_ / kBins);
}

void LineProfile::add(int32_t x_mdeg, int32_t cdbm) {
  // The bin keeps its highest reading: the crest of a ring it crosses.
  int16_t& bin = level_[static_cast<std::size_t>(bin_of(x_mdeg))];
  bin = std::max(bin, static_cast<int16_t>(std::clamp<int32_t>(cdbm, INT16_MIN + 1, INT16_MAX)));
  reached_low_mdeg_ = any_ ? std::min(reached_low_mdeg_, x_mdeg) : x_mdeg;
  reached_high_mdeg_ = any_ ? std::max(reached_high_mdeg_, x_mdeg) : x_mdeg;
  any_ = true;
}

int32_t LineProfile::lowest_cdbm(int32_t otherwise) const {
  int32_t lowest = INT32_MAX;
  for (const int16_t v : level_) {
    if (v != kEmpty) lowest = std::min<int32_t>(lowest, v);
  }
  return lowest == INT32_MAX ? otherwise : lowest;
}

int32_t LineProfile::highest_mdeg(int32_t otherwise) const {
  int32_t best = -1;
  for (int32_t i = 0; i < kBins; ++i) {
    const int16_t v = level_[static_cast<std::size_t>(i)];
    if (v != kEmpty && (best < 0 || v > level_[static_cast<std::size_t>(best)])) best = i;
  }
  if (best < 0) return otherwise;
  return bin_low_mdeg(best) + (bin_low_mdeg(best + 1) - bin_low_mdeg(best)) / 2;
}

LineProfile::Chord LineProfile::chord(int32_t level_cdbm, int32_t gap_mdeg) const {
  Chord c;
  int32_t first = -1;
  int32_t last = -1;
  for (int32_t i = 0; i < kBins; ++i) {
    const int16_t v = level_[static_cast<std::size_t>(i)];
    if (v == kEmpty || v < level_cdbm) continue;
    if (first < 0) first = i;
    last = i;
  }
  if (first < 0) return c;
  c.seen = true;
  c.low_mdeg = bin_low_mdeg(first);
  c.high_mdeg = bin_low_mdeg(last + 1);
  c.closed_low = reached_low_mdeg_ <= sat_i32(int64_t{c.low_mdeg} - gap_mdeg);
  c.closed_high = reached_high_mdeg_ >= sat_i32(int64_t{c.high_mdeg} + gap_mdeg);
  return c;
}

}  // namespace aa::fw
