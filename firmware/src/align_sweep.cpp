#include "aa/fw/align_sweep.hpp"

#include <algorithm>

namespace aa::fw {

int32_t Sweep::rate_mdeg_s(int32_t span_mdeg, uint32_t update_hz, int32_t per_hpbw_rate_mdeg_s) {
  const int64_t span = span_mdeg < 0 ? -int64_t{span_mdeg} : int64_t{span_mdeg};
  const int64_t per_sweep = std::max<int64_t>(1, int64_t{update_hz} * span / kReadings);
  return static_cast<int32_t>(std::min<int64_t>(per_hpbw_rate_mdeg_s, per_sweep));
}

void Sweep::begin(int32_t curvature_cdb_per_deg2) {
  curvature_ = curvature_cdb_per_deg2;
  fit_.reset(curvature_);
  fit_lowest_cdbm_ = best_cdbm_ = -20000;
  best_x_mdeg_ = 0;
  ticks_ = 0;
}

void Sweep::add(int32_t x_mdeg, int32_t cdbm) {
  if (cdbm > best_cdbm_) {
    best_cdbm_ = cdbm;
    best_x_mdeg_ = x_mdeg;
  }
  const int32_t floor_cdbm = best_cdbm_ - kFitDepthCdb;
  if (cdbm < floor_cdbm) return;
  if (fit_lowest_cdbm_ < floor_cdbm) {
    fit_.reset(curvature_);
    fit_lowest_cdbm_ = cdbm;
  }
  fit_lowest_cdbm_ = std::min(fit_lowest_cdbm_, cdbm);
  fit_.add(x_mdeg, cdbm);
}

Sweep::Trend Sweep::trend(int32_t filtered_cdbm, uint32_t catch_up_ticks) {
  if (++ticks_ <= catch_up_ticks) {
    start_cdbm_ = max_cdbm_ = filtered_cdbm;
    return Trend::undecided;
  }
  max_cdbm_ = std::max(max_cdbm_, filtered_cdbm);
  const bool rose = max_cdbm_ >= start_cdbm_ + kRiseCdb;
  if (filtered_cdbm >= (rose ? max_cdbm_ : start_cdbm_) - kFallCdb) return Trend::undecided;
  return rose ? Trend::past_peak : Trend::downhill;
}

}  // namespace aa::fw
