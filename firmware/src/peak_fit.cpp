#include "aa/fw/peak_fit.hpp"

#include "aa/fw/fixed_point.hpp"
#include "aa/fw/isqrt.hpp"

namespace aa::fw {

void PeakFit::reset(int32_t curvature_cdb_per_deg2) {
  *this = PeakFit{};
  k_ = curvature_cdb_per_deg2;
}

int64_t PeakFit::z_cdb(int32_t x_mdeg, int32_t rsl_cdbm) const {
  // k x^2 with x in mdeg: k [cdB/deg^2] x^2 [mdeg^2] / 10^6.
  return int64_t{rsl_cdbm} + sat_div_shifted(int64_t{k_} * x_mdeg * x_mdeg, 1000000, 0);
}

void PeakFit::add(int32_t x_mdeg, int32_t rsl_cdbm) {
  if (n_ >= kMaxSamples || x_mdeg > 30000 || x_mdeg < -30000) return;
  const int64_t z = z_cdb(x_mdeg, rsl_cdbm);
  if (n_ == 0) min_x_ = max_x_ = x_mdeg;
  if (x_mdeg < min_x_) min_x_ = x_mdeg;
  if (x_mdeg > max_x_) max_x_ = x_mdeg;
  ++n_;
  sx_ += x_mdeg;
  sxx_ += int64_t{x_mdeg} * x_mdeg;
  sz_ += z;
  sxz_ += int64_t{x_mdeg} * z;
  szz_ += z * z;
}

PeakEstimate PeakFit::estimate(int32_t min_span_mdeg) const {
  PeakEstimate e;
  e.samples = static_cast<int32_t>(n_);
  const int64_t det = n_ * sxx_ - sx_ * sx_;  // N^2 var(x): > 0 once x varies
  if (n_ < 8 || k_ <= 0 || max_x_ - min_x_ < min_span_mdeg || det <= 0) return e;
  // Slope m = 2 k x* / 10^6 (cdB/mdeg), in Q16.16: |m_num| < 2^44, so m_num 2^16 fits.
  const int64_t m_q16 = sat_div_shifted(n_ * sxz_ - sx_ * sz_, det, 16);
  // x* = m 10^6 / (2 k).
  e.peak_mdeg = sat_i32(sat_div_shifted(m_q16 * 1000000, 2 * int64_t{k_} * 65536, 0));
  // Intercept c = (sum z - m sum x) / N, and R* = c + k x*^2 / 10^6.
  const int64_t m_sx = sat_div_shifted(m_q16 * sx_, 65536, 0);
  const int64_t c = sat_div_shifted(sz_ - m_sx, n_, 0);
  e.peak_cdbm = sat_i32(c + sat_div_shifted(int64_t{k_} * e.peak_mdeg * e.peak_mdeg, 1000000, 0));
  // Residual of the least-squares line: SSE = sum z^2 - c sum z - m sum xz.
  const int64_t sse = szz_ - c * sz_ - sat_div_shifted(m_q16 * sxz_, 65536, 0);
  e.rms_residual_cdb = static_cast<int32_t>(isqrt(static_cast<uint64_t>(sse > 0 ? sse : 0) / static_cast<uint64_t>(n_)));
  e.spread_mdeg2 = det / n_;
  e.valid = true;
  return e;
}

}  // namespace aa::fw
