#pragma once
// One line of the search (a row along q1, or a climb along either axis): the
// levels seen along it, binned by position, and the chord they give. The
// sidelobes of a dish are rings around its main beam, and so is every level
// contour of its pattern (the link-down contour too): where a line crosses
// the region above a level, the middle of that chord is the line's closest
// approach to the beam, whatever rings lie inside. Used by the acquire mode
// (align_modes.hpp).
//
// Units: positions in mdeg along the line's axis, levels in cdBm. Storage:
// kBins int16 levels (cdBm, saturated to int16), 256 bytes; no heap.
#include <array>
#include <cstdint>

namespace aa::fw {

class LineProfile {
 public:
  // A bin is span / kBins wide: a 64 deg row in 0.5 deg bins, a climb line of
  // a few beamwidths in a few hundredths of one.
  static constexpr int32_t kBins = 128;

  struct Chord {
    bool seen = false;         // some bin at or above the level
    bool closed_low = false;   // readings reached gap beyond its low end: that edge is found
    bool closed_high = false;  // and beyond its high end
    int32_t low_mdeg = 0;      // the chord's ends (the outer edges of the bins above the level)
    int32_t high_mdeg = 0;
    int32_t mid_mdeg() const { return low_mdeg + (high_mdeg - low_mdeg) / 2; }
  };

  // A new line over [low_mdeg, high_mdeg] (low < high).
  void begin(int32_t low_mdeg, int32_t high_mdeg);
  // A reading taken at x (outside the span: the end bin).
  void add(int32_t x_mdeg, int32_t cdbm);
  // The lowest bin's level (the background the line saw), or `otherwise`
  // before any reading. kBins compares.
  int32_t lowest_cdbm(int32_t otherwise) const;
  // The middle of the highest bin (a ring's crest nearest the line's closest
  // approach: within sqrt(2 d s) of it, d its distance from the beam, s the
  // rings' spacing), or `otherwise` before any reading. kBins compares.
  int32_t highest_mdeg(int32_t otherwise) const;
  // The chord above level_cdbm: its ends, and whether the readings reached
  // gap_mdeg beyond each (dips narrower than the gap inside it, the nulls
  // between rings, do not end it). kBins compares.
  Chord chord(int32_t level_cdbm, int32_t gap_mdeg) const;
  // Whether readings were taken at or beyond x on the side the sign of
  // `direction` gives (false before any reading).
  bool reached_beyond(int32_t x_mdeg, int32_t direction) const {
    return any_ && (direction > 0 ? reached_high_mdeg_ >= x_mdeg : reached_low_mdeg_ <= x_mdeg);
  }

 private:
  static constexpr int16_t kEmpty = INT16_MIN;  // a bin no reading fell in
  int32_t bin_of(int32_t x_mdeg) const;
  int32_t bin_low_mdeg(int32_t bin) const;

  std::array<int16_t, kBins> level_{};
  int32_t low_mdeg_ = 0;
  int32_t span_mdeg_ = 1;
  int32_t reached_low_mdeg_ = 0;   // the lowest and highest positions read
  int32_t reached_high_mdeg_ = 0;
  bool any_ = false;
};

}  // namespace aa::fw
