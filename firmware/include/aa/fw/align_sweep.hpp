#pragma once
// One peak sweep along an axis: the readings the known-curvature fit may use
// (the main beam only), the best reading, and how the filtered level went
// (still rising, fallen from the start, or past the peak). Used by the peak
// mode (align_modes.hpp).
//
// Units: x in mdeg from the sweep's origin, levels in cdBm.
#include <cstdint>

#include "aa/fw/peak_fit.hpp"

namespace aa::fw {

class Sweep {
 public:
  enum class Trend : uint8_t { undecided, downhill, past_peak };

  static constexpr int32_t kFitDepthCdb = 1000;  // the known-curvature parabola holds this far below the peak
  static constexpr int32_t kRiseCdb = 30;        // a sweep that rose this much found the uphill side
  static constexpr int32_t kFallCdb = 150;       // filtered fall (5 x its noise) that ends or turns a sweep
  static constexpr int64_t kReadings = 12;       // a sweep's fit needs 8 readings in its span: 12 over the sweep

  // The rate for a sweep of span_mdeg: no faster than per_hpbw_rate (enough
  // readings per beamwidth for the fit), and kReadings over the span at least.
  static int32_t rate_mdeg_s(int32_t span_mdeg, uint32_t update_hz, int32_t per_hpbw_rate_mdeg_s);

  void begin(int32_t curvature_cdb_per_deg2);
  // A reading at x. Readings far below the sweep's best (towards a null, on a
  // sidelobe) would bend the fit: they are left out, and a fit that began
  // down there starts again.
  void add(int32_t x_mdeg, int32_t cdbm);
  // Once per tick with the filtered level. For the first catch_up_ticks the
  // level still tells how the last move ended: undecided.
  Trend trend(int32_t filtered_cdbm, uint32_t catch_up_ticks);
  PeakEstimate estimate(int32_t min_span_mdeg) const { return fit_.estimate(min_span_mdeg); }
  int32_t best_x_mdeg() const { return best_x_mdeg_; }

 private:
  PeakFit fit_;
  int32_t curvature_ = 0;
  int32_t best_cdbm_ = -20000;
  int32_t best_x_mdeg_ = 0;
  int32_t fit_lowest_cdbm_ = -20000;
  uint32_t ticks_ = 0;
  int32_t start_cdbm_ = 0;  // filtered level once it caught up
  int32_t max_cdbm_ = 0;    // highest filtered level since
};

}  // namespace aa::fw
