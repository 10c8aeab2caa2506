#pragma once
// Where the main-beam peak lies along one axis, from RSL samples taken while
// the axis sweeps. Near its peak the beam's loss in dB is a parabola whose
// curvature the antenna fixes: loss = k (x - x*)^2 with k = 12 / HPBW^2 dB/deg^2
// (the installer's beamwidth). With k known the fit is linear in two unknowns:
//   z = y + k x^2 = (R* - k x*^2) + 2 k x* x,
// a straight-line least-squares fit of z against x, so one sweep that need
// not even bracket the peak gives x* and the peak level R*.
//
// Units: x in mdeg relative to an origin set at reset (|x| <= 30 000), y in
// cdBm, k in cdB/deg^2. All sums are int64 (N <= kMaxSamples keeps them far
// from overflow); the solution uses 64-bit division, rounded.
#include <cstdint>

namespace aa::fw {

struct PeakEstimate {
  bool valid = false;        // enough samples, spread over enough angle
  int32_t peak_mdeg = 0;     // x* (relative to the origin)
  int32_t peak_cdbm = 0;     // R*
  int32_t rms_residual_cdb = 0;  // how well the parabola fits (a sidelobe or a null fits badly)
  int32_t samples = 0;
  int64_t spread_mdeg2 = 0;      // sum (x - mean x)^2: var(x*) = sigma^2 / (4 k^2 spread)
};

class PeakFit {
 public:
  static constexpr int32_t kMaxSamples = 1024;

  void reset(int32_t curvature_cdb_per_deg2);
  // Ignored beyond kMaxSamples or |x| > 30 000 mdeg.
  void add(int32_t x_mdeg, int32_t rsl_cdbm);
  // min_span_mdeg: the samples must cover at least this range of x.
  PeakEstimate estimate(int32_t min_span_mdeg) const;

 private:
  int64_t z_cdb(int32_t x_mdeg, int32_t rsl_cdbm) const;

  int32_t k_ = 0;
  int64_t n_ = 0, sx_ = 0, sxx_ = 0, sz_ = 0, sxz_ = 0, szz_ = 0;
  int32_t min_x_ = 0, max_x_ = 0;
};

}  // namespace aa::fw
