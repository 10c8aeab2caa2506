#include "aa/fw/step_detector.hpp"

#include <algorithm>

#include "aa/fw/fixed_point.hpp"
#include "aa/fw/isqrt.hpp"

namespace aa::fw {
namespace {

// n (n^2 - 1) = 12 x the sum of squared deviations of n equally spaced points.
constexpr int64_t spread12(int64_t n) { return n * (n * n - 1); }

int64_t sqrt_q(int64_t v) { return static_cast<int64_t>(isqrt(static_cast<uint64_t>(std::max<int64_t>(v, 0)))); }

// e^-x, x and the result Q30 (x >= 0): halved until x <= 1/64, a cubic there
// (error < x^4 / 24 < 1e-8), then squared back.
int64_t exp_neg_q30(int64_t x_q30) {
  constexpr int64_t kOne = int64_t{1} << 30;
  if (x_q30 >= 20 * kOne) return 0;
  int halvings = 0;
  while (x_q30 > kOne / 64) {
    x_q30 >>= 1;
    ++halvings;
  }
  const int64_t x2 = x_q30 * x_q30 >> 30;
  const int64_t x3 = x2 * x_q30 >> 30;
  int64_t e = kOne - x_q30 + x2 / 2 - x3 / 6;
  while (halvings-- > 0) e = e * e >> 30;
  return e;
}

// trunc(p / s) < x for s > 0, without the division: for p >= 0 the
// quotient is floor(p / s), below the integer x iff p < x s; for p < 0 it is
// ceil(p / s), below x iff p <= (x - 1) s. |x s| < 2^63 by the caller.
bool trunc_div_below(int64_t p, int64_t s, int64_t x) { return p >= 0 ? p < x * s : p <= (x - 1) * s; }

// trunc(a / b) of int32 operands, as div_trunc() gives it (SDIV).
int64_t div32(int32_t a, int32_t b) { return a / b; }

}  // namespace

StepDetector::StepDetector() = default;

bool StepDetector::configure(const Config& config) {
  const bool ok = config.update_hz >= 1 && config.update_hz <= 1000 && config.agc_tau_ms <= 10000 &&
                  config.min_drop_cdb >= 1 && config.min_drop_cdb <= 10000 && config.max_fade_rate_cdb_per_s >= 1 &&
                  config.max_fade_rate_cdb_per_s <= 100000 && config.noise_cdb >= 0 && config.noise_cdb <= 10000;
  if (!ok) return false;
  config_ = config;
  // b = ceil(update_hz / kMaxBlockHz): blocks at most kMaxBlockHz.
  block_ = (config.update_hz + kMaxBlockHz - 1) / kMaxBlockHz;
  const uint64_t block_per_1000s = uint64_t{1000} * config.update_hz / block_;  // f_b x 1000
  // N = ceil(kPreMs f_b / 1000); g = ceil(2 tau f_b).
  pre_ = std::clamp(static_cast<std::size_t>((kPreMs * block_per_1000s + 999999) / 1000000), kMinPre, kMaxPre);
  gap_ = std::min(static_cast<std::size_t>((2 * config.agc_tau_ms * block_per_1000s + 999999) / 1000000), kMaxGap);
  const std::size_t first_blocks = 2 * pre_ + gap_ + kMinPost;  // before the first evaluation
  derive_per_block_ = (kMaxPost - kMinPost + first_blocks) / first_blocks;  // ceil(78 / first_blocks)
  // The AGC's decay per block, q = e^(-1 / (tau f_b)) (none without an AGC),
  // and the tilt its tail gives the least-squares slope of "after" per cdB of
  // the drop: at most q^(g-1) left at the first block of "after" (the fall
  // anywhere in the gap's first block), then q^k:
  //   tail(m) = q^(g-1) sum_k<m q^k 6 (m - 1 - 2k) / (m (m^2 - 1)), a fall.
  int64_t q_q30 = 0;
  if (config.agc_tau_ms > 0) q_q30 = exp_neg_q30((int64_t{1} << 30) * 1000000 / (int64_t{config.agc_tau_ms} * static_cast<int64_t>(block_per_1000s)));
  int64_t first_q30 = int64_t{1} << 30;
  for (std::size_t i = 1; i < gap_; ++i) first_q30 = first_q30 * q_q30 >> 30;
  for (std::size_t mi = kMinPost; mi <= kMaxPost; ++mi) {
    const int64_t m = static_cast<int64_t>(mi);
    int64_t sum_q30 = 0;  // sum q^(g-1+k) (m - 1 - 2k), |.| < 2^30 x 60 x 60
    int64_t qk_q30 = first_q30;
    for (int64_t k = 0; k < m && qk_q30 > 0; ++k) {
      sum_q30 += qk_q30 * (m - 1 - 2 * k);
      qk_q30 = qk_q30 * q_q30 >> 30;
    }
    tail_q16_[mi] = static_cast<int32_t>(std::max<int64_t>(sum_q30 * 6 / spread12(m) >> 14, 0));
    // The oldest third's share of the tail: q^(g-1) (1/k) sum_i<k q^i.
    const int64_t k = m / 3;
    int64_t third_q30 = 0;
    qk_q30 = first_q30;
    for (int64_t i = 0; i < k; ++i) {
      third_q30 += qk_q30;
      qk_q30 = qk_q30 * q_q30 >> 30;
    }
    third_tail_q16_[mi] = static_cast<int32_t>(third_q30 / k >> 14);
  }
  // f_gap = 1 - (1/g) sum_k<g q^k: the gap's readings show at least that
  // share of a step (the fall at the end of the gap's first block).
  int64_t gap_sum_q30 = 0;
  int64_t qk_q30 = int64_t{1} << 30;
  for (std::size_t k = 0; k < gap_; ++k) {
    gap_sum_q30 += qk_q30;
    qk_q30 = qk_q30 * q_q30 >> 30;
  }
  gap_share_q16_ = gap_ == 0 ? 0 : 65536 - (gap_sum_q30 / static_cast<int64_t>(gap_) >> 14);
  // The most m that calls a step within kBudgetMs: (g + m + 2) / f_b, the
  // fall up to a block before the gap's first, and a block to spare.
  const std::size_t budget_blocks = static_cast<std::size_t>(uint64_t{kBudgetMs} * block_per_1000s / 1000000);
  budget_post_ = budget_blocks > gap_ + 2 + kMinPost ? budget_blocks - gap_ - 2 : kMinPost;
  config_.noise_cdb = -1;  // derive_thresholds() for this noise
  set_noise(config.noise_cdb);
  restart();
  return true;
}

void StepDetector::set_noise(int32_t noise_cdb) {
  const int32_t sigma = std::clamp<int32_t>(noise_cdb, 1, 10000);
  if (sigma == config_.noise_cdb) return;
  config_.noise_cdb = sigma;
  sigma_b2_q4_ = int64_t{sigma} * sigma * 16 / block_;  // sigma_b^2 = sigma^2 / b
  derive_thresholds();
}

// The scalars at once; the per-m rms tables (three square roots per m) a
// few m per block (derive_some()), complete before evaluate() reads them.
void StepDetector::derive_thresholds() {
  const int64_t n = static_cast<int64_t>(pre_);
  const int64_t n2 = 2 * n;
  const int64_t g = static_cast<int64_t>(gap_);
  const int64_t sigma_b2_q16 = block_variance_q16();
  sigma_gap_q8_ = g == 0 ? 0 : sqrt_q(div_trunc(sigma_b2_q16, g) + div_trunc(sigma_b2_q16, n));
  straight_tol_before_ = straight_tol_sq(n);
  straight_tol_trend_ = straight_tol_sq(n2);
  // Half the fastest fade's slope, Q8 cdB per block: R b / (2 update_hz).
  half_fade_q8_ = int64_t{config_.max_fade_rate_cdb_per_s} * block_ * 128 / config_.update_hz;
  // Both of these compare a root, floor(sqrt(v)) <= q, as v < (q + 1)^2
  // (the same for every integer v >= 0), so they need no root; and v does
  // not grow with m, so the least m that passes is found by bisection (7
  // steps, not 78: at a large noise each is a 64-bit division).
  const auto least_m = [](std::size_t lo, std::size_t hi, auto passes) {  // hi if none in [lo, hi)
    while (lo < hi) {
      const std::size_t mid = lo + (hi - lo) / 2;
      if (passes(static_cast<int64_t>(mid))) hi = mid;
      else lo = mid + 1;
    }
    return lo;
  };
  // separating: the least m whose slope tells the fastest fade from a level,
  // kSlopeSigmasX2 sigma_slope(m) <= 2 half_fade (kMaxPost if none).
  const int64_t slope_bound = half_fade_q8_ * 2 / kSlopeSigmasX2 + 1;
  const std::size_t separating = least_m(kMinPost, kMaxPost, [&](int64_t m) {
    return div_trunc(sigma_b2_q16 * 12, spread12(m)) < slope_bound * slope_bound;
  });
  // post_max: the first m with kDetectSigmas sigma_r(m) <= D_min / 2 (kMaxPost if none).
  const int64_t drop_bound = int64_t{config_.min_drop_cdb} * 256 / (kDetectSigmas * 2) + 1;
  const int64_t sigma_b2_q16_n = div_trunc(sigma_b2_q16, n);
  post_max_ = least_m(kMinPost, kMaxPost, [&](int64_t m) {
    return div_trunc(sigma_b2_q16, m) + sigma_b2_q16_n < drop_bound * drop_bound;
  });
  slope_min_post_ = std::min(std::max(separating, budget_post_), kMaxPost);
  // Fades told apart: the trend's slope rms, sigma_b sqrt(12 / (2N (4N^2 - 1)))
  // per block, times kCellSigmas, within kCellTrendCdbPerS / f_b:
  // 12 kCellSigmas^2 sigma_b^2 f_b^2 <= kCellTrendCdbPerS^2 spread(2N).
  const int64_t k = kCellSigmas;
  const int64_t f_b = static_cast<int64_t>(config_.update_hz / block_);
  fast_ = 12 * k * k * sigma_b2_q4_ * f_b * f_b <= 16 * kCellTrendCdbPerS * kCellTrendCdbPerS * spread12(n2);
  // Long enough for the slope test to judge a step for as many blocks again.
  post_max_ = std::min(std::max(post_max_, 2 * slope_min_post_), kMaxPost);
  derived_below_ = kMaxPost + 1;
  cached_windows_ = 0;  // judged against the former noise
}

// The rms tables for up to count more m (from kMaxPost down).
void StepDetector::derive_some(std::size_t count) {
  const int64_t n = static_cast<int64_t>(pre_);
  const int64_t d_min_q8 = int64_t{config_.min_drop_cdb} * 256;
  const int64_t sigma_b2_q16 = block_variance_q16();
  for (; count > 0 && derived_below_ > kMinPost; --count) {
    const std::size_t mi = --derived_below_;
    const int64_t m = static_cast<int64_t>(mi);
    sigma_r_q8_[mi] = static_cast<int32_t>(sqrt_q(div_trunc(sigma_b2_q16, m) + div_trunc(sigma_b2_q16, n)));
    // The slope of m blocks: var = 12 sigma_b^2 / (m (m^2 - 1)).
    slope_sigma_q8_[mi] = static_cast<int32_t>(sqrt_q(div_trunc(sigma_b2_q16 * 12, spread12(m))));
    third_sigma_q8_[mi] = static_cast<int32_t>(sqrt_q(div_trunc(sigma_b2_q16, m / 3) + div_trunc(sigma_b2_q16, m - m / 3)));
    const int64_t need_q8 = std::max(kDetectSigmas * sigma_r_q8_[mi], d_min_q8);  // >= 256
    drop_bound_[mi] = static_cast<int32_t>((need_q8 - 2) * n * m / 256);
  }
}

void StepDetector::restart() {
  lead_before_ = lead_trend_ = {};
  cached_windows_ = 0;
  next_ = 0;
  count_ = 0;
  block_sum_ = 0;
  block_fill_ = 0;
  verdict_ = {};
}

void StepDetector::add(int32_t cdbm, bool still) {
  if (!still) restart();
  block_sum_ += std::clamp(cdbm, kMinCdbm, kMaxCdbm);  // <= 10 x 11000
  if (++block_fill_ < block_) return;
  const int32_t b = static_cast<int32_t>(block_);
  push((block_sum_ - b / 2) / b);  // rounded (the sum is negative)
  block_sum_ = 0;
  block_fill_ = 0;
  evaluate();
}

void StepDetector::push(int32_t block_cdbm) {
  const auto h = static_cast<int16_t>(block_cdbm);  // a mean of clamped readings: within the ADC range
  history_[next_] = h;
  history_[next_ + kCapacity] = h;
  next_ = (next_ + 1) % kCapacity;
  if (count_ < kCapacity) ++count_;
  derive_some(derive_per_block_);
  lead(lead_before_, pre_);
  lead(lead_trend_, 2 * pre_);
}

// A window of the first split, ending kMinPost + g blocks before the newest,
// moves on by the block that came that many blocks ago (once there is one),
// and loses its oldest once it holds len.
void StepDetector::lead(Sums& w, std::size_t len) {
  const std::size_t ago = kMinPost + gap_;
  if (count_ <= ago) return;
  w.add_newest(blocks_ago(ago));
  if (count_ > ago + len) w.drop_oldest(blocks_ago(ago + len));
}

StepDetector::Sums StepDetector::Sums::relative_to(int32_t base) const {
  const int64_t nn = n, b = base;
  Sums w;
  w.n = n;
  w.sy = static_cast<int32_t>(sy - nn * b);                    // |.| <= 3.3e6
  w.sty = static_cast<int32_t>(sty - b * (nn * (nn - 1) / 2));  // |.| <= 5e8
  w.stty = stty - b * ((nn - 1) * nn * (2 * nn - 1) / 6);
  w.syy = syy - 2 * b * sy + nn * b * b;
  return w;
}

StepDetector::Sums StepDetector::sums(std::size_t lo, std::size_t n) const {
  Sums w;
  for (std::size_t j = lo + n; j-- > lo;) w.add_oldest(y(j));
  return w;
}

void StepDetector::slide_older(Sums& w, std::size_t lo) const {
  w.drop_newest(y(lo + static_cast<std::size_t>(w.n) - 1));
  w.add_oldest(y(lo - 1));
}

// A level: the slope's significance, s^2 Sxx = 3 cxy2^2 / spread, within
// kTrendSigmas^2 sigma_b^2 (Q4: x16).
bool StepDetector::is_level(const Line& w) const {
  const int64_t cxy2 = w.cxy2();
  return 3 * cxy2 * cxy2 * 16 <= kTrendSigmas * kTrendSigmas * sigma_b2_q4_ * spread12(w.n);
}

// "before" and "trend" are levels, "before" fits its line (SSR = Syy - Sy^2
// / N - 3 cxy2^2 / spread <= kFitSigmas^2 sigma_b^2 (N - 2)), and both are
// straight (their Legendre P2 coefficients). Each is the same for y taken
// about any base: Syy - floor(Sy^2 / N) is the ceiling of the exact sum of
// squared deviations, and cxy2 and the P2 coefficient do not change.
bool StepDetector::windows_pass(const Sums& before, const Sums& trend) const {
  if (!is_level(before) || !is_level(trend)) return false;
  const int64_t n = before.n;
  const int64_t cxy2 = before.cxy2();
  const int64_t ssr = before.syy - div_trunc(int64_t{before.sy} * before.sy, n) - div_trunc(3 * cxy2 * cxy2, spread12(n));
  if (ssr * 4 * 16 > kFitSigmasX2 * kFitSigmasX2 * sigma_b2_q4_ * (n - 2)) return false;
  return is_straight(before, straight_tol_before_) && is_straight(trend, straight_tol_trend_);
}

// A level that stays: its least-squares fall rate, -6 cxy2 / spread, rises
// no more than kSlopeSigmas of its rms and falls no more than kFallSigmas
// beyond the AGC's tail after a drop r (a missed call is made a block later;
// a fade taken for a step costs a peak).
bool StepDetector::stays(Line w, int64_t r_q8, std::size_t m) const {
  // fall_q8 = trunc(-6 x 256 cxy2 / spread), compared without the division:
  // |cxy2| <= 2 (m^2 / 4) 10^4 = 3.2e7, the bounds below 10^7, spread(m) < 5.2e5.
  const int64_t fall_num = -6 * 256 * w.cxy2();
  const int64_t spread = spread12(w.n);
  const int64_t slope_sigma_q8 = slope_sigma_q8_[m];
  const int64_t rise_limit_q8 = -kSlopeSigmasX2 * slope_sigma_q8 / 2;
  const int64_t fall_limit_q8 = kFallSigmasX2 * slope_sigma_q8 / 2 + (r_q8 * tail_q16_[m] >> 16);
  return !trunc_div_below(fall_num, spread, rise_limit_q8) && trunc_div_below(fall_num, spread, fall_limit_q8 + 1);
}

// Straight: |12 sum P2 y| <= kCurveSigmas 12 sigma_b sqrt(sum P2^2), with
// 12 sum P2 y = 3 sum u^2 y - (n^2 - 1) sum y, u = 2 t - (n - 1),
// sum u^2 y = 4 sum t^2 y - 4 (n - 1) sum t y + (n - 1)^2 sum y,
// and sum P2^2 = n (n^2 - 1) (n^2 - 4) / 180.
bool StepDetector::is_straight(const Sums& w, int64_t tol_sq) const {
  const int64_t nn = w.n;
  const int64_t c = nn - 1;
  const int64_t sy = w.sy, sty = w.sty;
  const int64_t p2y12 = 3 * (4 * w.stty - 4 * c * sty + c * c * sy) - (nn * nn - 1) * sy;  // |.| <= 1e12
  const int64_t p2y12_sq = (p2y12 / 16) * (p2y12 / 16);  // < 4e21 / 256: int64
  return p2y12_sq <= tol_sq;
}

// (12 kCurveSigmas)^2 sigma_b^2 sum P2^2, over 256 (the /16 in is_straight()),
// for a window of n blocks: once per noise for "before" and "trend".
int64_t StepDetector::straight_tol_sq(int64_t nn) const {
  const int64_t per_noise = 144 * kCurveSigmas * kCurveSigmas * sigma_b2_q4_ / 16;  // 1296 sigma_b2_q4 < 4.1e18 at a noise of 100 dB: int64
  const int64_t shape = spread12(nn) * (nn * nn - 4) / 180;
  // Saturated: a noise this large (tens of dB) passes every window as straight,
  // as the exact bound beyond int64 would.
  if (shape > 0 && per_noise > INT64_MAX / shape) return INT64_MAX;
  return per_noise * shape / 256;
}

// The oldest third of "after" (k = m / 3 blocks) against the rest: their
// means within kSlopeSigmas of the difference's rms, sigma_b sqrt(1/k +
// 1/(m - k)), either way, beyond the AGC's tail after a drop r:
// r q^(g-1) (1/k) sum_i<k q^i at most.
bool StepDetector::flat_after(int32_t m, int32_t after_sy, int32_t oldest_third_sy, int64_t r_q8) const {
  const int32_t k = m / 3;
  const int32_t rest_sy = after_sy - oldest_third_sy;  // |.| x 256 <= 80 x 10^4 x 256: int32
  const int64_t d_q8 = div32(oldest_third_sy * 256, k) - div32(rest_sy * 256, m - k);
  const int64_t tol_q8 = kSlopeSigmasX2 * int64_t{third_sigma_q8_[static_cast<std::size_t>(m)]} / 2;
  return d_q8 >= -tol_q8 && d_q8 <= tol_q8 + (r_q8 * third_tail_q16_[static_cast<std::size_t>(m)] >> 16);
}

void StepDetector::evaluate() {
  verdict_ = {};
  if (!fast_) return;
  const std::size_t count = count_;
  const std::size_t n_pre = pre_;
  const std::size_t gap = gap_;
  if (count < 2 * n_pre + gap + kMinPost) return;
  derive_some(kMaxPost);  // none left after a restart(); all of them after a set_noise() in mid-history
  oldest_ = (next_ + kCapacity - count) % kCapacity;
  base_ = blocks_ago(0);
  const int64_t n = static_cast<int64_t>(n_pre);
  const int64_t g = static_cast<int64_t>(gap);
  // The fastest fade's fall per block, R / f_b, Q8 cdB: over the whole span
  // (2N + g + m blocks) a fade falls no more than that many times it.
  const int64_t fade_step_q8 = 2 * half_fade_q8_;
  const int64_t d_min_q8 = int64_t{config_.min_drop_cdb} * 256;
  const int32_t d_min32_q8 = config_.min_drop_cdb * 256;  // <= 2.6e6
  constexpr auto kDetectSigmas32 = static_cast<int32_t>(kDetectSigmas);
  int64_t best_r_q8 = 0, best_sigma_q8 = 1;
  std::size_t best_m = 0;
  int32_t best_total = 0;
  const std::size_t last_m = std::min(post_max_, count - 2 * n_pre - gap);
  // The windows of the first split; each further split moves them one block
  // older ("after" grows). At every split the loop slides only what the drop
  // and gap tests need (sum h of "after", "before" and the gap); the rest is
  // brought to a split when it gets that far (few do after the gap test):
  // "trend"'s line, "after"'s sum t h and oldest third, and the full sums of
  // "before" and "trend" for a split whose windows were not judged at an
  // earlier evaluation. The cost per split is a few loads, adds, multiplies
  // and SDIVs (QEMU: 78 splits after a 50 dB slip at 100 Hz, 11 900
  // instructions, 40 500 before).
  const int16_t* const h = &history_[oldest_];  // block j, cdBm: h[j] (y = h[j] - base_)
  const int32_t base = base_;
  Sums full_before = lead_before_.relative_to(base);
  Sums full_trend = lead_trend_.relative_to(base);
  std::size_t full_lo_b = count - kMinPost - gap - n_pre;  // where full_before and full_trend are
  // The first split's windows are new: judge them once, for the splits of
  // the evaluations to come.
  for (std::size_t w = window_pass_bits_.size(); w-- > 1;) {
    window_pass_bits_[w] = window_pass_bits_[w] << 1 | window_pass_bits_[w - 1] >> 31;
  }
  window_pass_bits_[0] = window_pass_bits_[0] << 1 | (windows_pass(full_before, full_trend) ? 1u : 0u);
  cached_windows_ = std::min(cached_windows_ + 1, kWindowBits);
  // The windows' sums over h itself (cdBm), not y, as plain integers, so
  // that the loop keeps them in registers and subtracts no base: sum h, and
  // sum t h where a slope needs it (within N + g + m <= 200 blocks of |h| <=
  // 11000: |sum h| <= 2.2e6, |sum t h| <= 2.2e8, int32). The drop test's
  // A m - B N is the same over h as over y, and cxy2 too; the means take y.
  const int16_t* oldest_after = h + count - kMinPost;
  int32_t after_sy = 0, after_sty = 0;
  for (int32_t t = 0; t < static_cast<int32_t>(kMinPost); ++t) {
    after_sy += oldest_after[t];
    after_sty += t * oldest_after[t];
  }
  // "after"'s sum t h and its oldest third, at split shape_m: brought up to
  // a split only when its shape is judged (few get there), so that the loop
  // over every split slides as little as it can.
  std::size_t shape_m = kMinPost;
  int32_t shape_sy = after_sy;
  int32_t oldest_third_sy = *oldest_after;  // kMinPost / 3 = 1 block
  std::size_t third_len = kMinPost / 3, third_phase = kMinPost % 3;
  int32_t gap_sy = 0;
  for (std::size_t k = 1; k <= gap; ++k) gap_sy += oldest_after[-static_cast<std::ptrdiff_t>(k)];
  int32_t before_sy = lead_before_.sy;
  int32_t trend_sy = lead_trend_.sy, trend_sty = lead_trend_.sty;
  std::size_t trend_m = kMinPost;  // the split whose "trend" they are
  // The newest slope_min_post_ blocks: "after" at that split.
  const std::size_t slope_min_post = slope_min_post_;
  const int16_t* const newest = h + count - std::min(slope_min_post, count);
  int32_t newest_sy = 0, newest_sty = 0;
  for (int32_t t = 0; newest + t < h + count; ++t) {
    newest_sy += newest[t];
    newest_sty += t * newest[t];
  }
  const std::size_t judged_below = cached_windows_;
  const auto n_before = static_cast<int32_t>(n_pre);
  const auto n_trend = static_cast<int32_t>(2 * n_pre);
  const auto g32 = static_cast<int32_t>(gap);
  const int64_t spread_trend = spread12(2 * n);
  for (std::size_t m = kMinPost; m <= last_m; ++m) {
    if (m > kMinPost) {
      // The block that joins "after"; "before" loses its newest block to
      // the gap and gains the one before it.
      --oldest_after;
      const int32_t joins = *oldest_after;
      after_sy += joins;
      const int16_t* const newest_before = oldest_after - gap;
      const int32_t leaves = *newest_before;
      gap_sy += leaves - joins;  // 0 without a gap
      before_sy += newest_before[-n_before] - leaves;
    }
#if AA_FW_HOST_ARITHMETIC
    // On the host, the splits that fail the drop test below (nearly all on
    // a steady link) are slid past in a loop of their own that holds only
    // the sums it slides: the same sums and verdicts, fewer instructions a
    // split. The image keeps the one loop (its worst tick, issue 13).
    while (before_sy * static_cast<int32_t>(m) - after_sy * n_before <= drop_bound_[m]) {
      if (++m > last_m) break;
      --oldest_after;
      const int32_t joins = *oldest_after;
      after_sy += joins;
      const int32_t leaves = oldest_after[-static_cast<std::ptrdiff_t>(gap)];
      gap_sy += leaves - joins;
      before_sy += oldest_after[-static_cast<std::ptrdiff_t>(gap) - n_before] - leaves;
    }
    if (m > last_m) break;
#endif
    // The drop test first, bounded without a division (most splits fail
    // it): r_q8 = trunc(A / N) - trunc(B / m) < A / N - B / m + 2 (A, B the
    // sums of "before" and "after", x 256), so where 256 (A m - B N) + 2 N m
    // <= need N m, r_q8 is short of need too; for integers that is
    // A m - B N <= floor((need - 2) N m / 256).
    const auto m32 = static_cast<int32_t>(m);
    if (before_sy * m32 - after_sy * n_before <= drop_bound_[m]) continue;  // |.| <= 1.8e8
    // Its windows, judged at an earlier evaluation; the others are judged
    // last (all tests must pass, so their order only sets the cost).
    const std::size_t age = m - kMinPost;
    const bool judged = age < judged_below;
    if (judged && (window_pass_bits_[age / 32] >> (age % 32) & 1u) == 0) continue;
    // Sums of y, means and drops, Q8 cdB: |sum y| x 256 <= 2N x 10^4 x 256
    // < 2^31, and r, 5 sigma_r (<= 1.6e7) and D_min below 2^31 too: int32.
    const int32_t after_y = after_sy - m32 * base;
    const int32_t before_y = before_sy - n_before * base;
    const int32_t sigma32_q8 = sigma_r_q8_[m];
    const int32_t after32_q8 = after_y * 256 / m32;
    const int32_t before32_q8 = before_y * 256 / n_before;
    const int32_t r32_q8 = before32_q8 - after32_q8;
    if (r32_q8 < kDetectSigmas32 * sigma32_q8 || r32_q8 < d_min32_q8) continue;
    const int64_t sigma_q8 = sigma32_q8, after_q8 = after32_q8, before_q8 = before32_q8, r_q8 = r32_q8;
    // The fall lies in the gap: mean(before) - mean(gap) >= r f_gap - kGapSigmas sigma_gap.
    const int32_t gap_y = gap_sy - g32 * base;
    if (gap > 0) {
      const int64_t gap_fall_q8 = before_q8 - div32(gap_y * 256, g32);
      if (gap_fall_q8 < (r_q8 * gap_share_q16_ >> 16) - kGapSigmas * sigma_gap_q8_) continue;
    }
    // Below the trend's line at the centre of "after": its level plus s h,
    // s h = 3 cxy2 (2N + m + 2g) / spread(2N), short of D_min:
    // level + trunc(s h) - mean(after) < D_min (|.| < 2^23, x spread < 2^47).
    const int64_t mm = static_cast<int64_t>(m);
    // "trend" brought to this split (few need it: here, not every split).
    for (; trend_m < m; ++trend_m) {
      const int32_t leaves = h[count - trend_m - 1 - gap];  // its newest block, Line::slide_older()
      trend_sy -= leaves;
      trend_sty += trend_sy - (n_trend - 1) * leaves;
      trend_sy += h[count - trend_m - 1 - gap - 2 * n_pre];
    }
    const int64_t trend_q8 = div32((trend_sy - n_trend * base) * 256, n_trend);
    const int64_t trend_cxy2 = Line{n_trend, trend_sy, trend_sty}.cxy2();
    if (trunc_div_below(3 * trend_cxy2 * (int64_t{n_trend} + mm + 2 * g) * 256, spread_trend, d_min_q8 - trend_q8 + after_q8)) {
      continue;
    }
    // Within what a fade can do, "after" stays, all of it and its newest
    // part; its oldest third is not above the rest (the fall inside "after").
    if (r_q8 <= fade_step_q8 * (2 * n + g + mm)) {
      if (m < slope_min_post) continue;
      for (; shape_m < m; ++shape_m) {
        const int32_t joins = h[count - shape_m - 1];  // the block that joins "after" at split shape_m + 1
        after_sty += shape_sy;
        shape_sy += joins;
        oldest_third_sy += joins;
        third_phase = third_phase == 2 ? 0 : third_phase + 1;  // (shape_m + 1) % 3
        if (third_phase == 0) {
          ++third_len;  // (shape_m + 1) / 3
        } else {
          oldest_third_sy -= h[count - shape_m - 1 + third_len];  // the third did not grow: its newest leaves
        }
      }
      if (!stays(Line{m32, after_sy, after_sty}, r_q8, m) ||
          !stays(Line{static_cast<int32_t>(slope_min_post), newest_sy, newest_sty}, r_q8, slope_min_post) ||
          !flat_after(m32, after_y, oldest_third_sy - m32 / 3 * base, r_q8)) {
        continue;
      }
    }
    if (!judged) {
      for (const std::size_t lo_b = count - m - gap - n_pre; full_lo_b > lo_b; --full_lo_b) {
        slide_older(full_before, full_lo_b);
        slide_older(full_trend, full_lo_b - n_pre);
      }
      if (!windows_pass(full_before, full_trend)) continue;
    }
    // The largest r / sigma_r of the splits that pass.
    if (r_q8 * best_sigma_q8 > best_r_q8 * sigma_q8) {
      best_r_q8 = r_q8;
      best_sigma_q8 = sigma_q8;
      best_m = m;
      best_total = before_y + gap_y + after_y;  // sum y from the oldest block of "before" on
    }
  }
  if (best_m == 0) return;
  verdict_.step = true;
  verdict_.drop_cdb = static_cast<int32_t>(std::min<int64_t>(best_r_q8 / 256, 100000));
  const std::size_t fall = change_point(count - best_m - gap - n_pre, count - best_m, best_total);
  verdict_.ago_ms = static_cast<uint32_t>((count - fall) * block_ * 1000 / config_.update_hz);
}

// When it fell: where the cumulative sum of "before" to "after" about their
// mean peaks, C_p = sum_{lo<=j<p} y_j - (p - lo) mean (the change point's
// least-squares estimate; the split only bounds it, and a split that holds
// the fall inside "after" passes too); the split's own block if none is
// above 0.
std::size_t StepDetector::change_point(std::size_t lo, std::size_t split, int32_t total) const {
  // span x C_p, stepped by span y_(p-1) - total = span h_(p-1) - (total +
  // span base): span = N + g + m <= 200 blocks of |y| <= 10^4, so |total| <=
  // 2e6 and |span x C_p| <= 2 x 200 x 2e6 = 8e8; span |h| <= 2.2e6: int32.
  const int16_t* const h = &history_[oldest_];
  const std::size_t count = count_;
  const auto span = static_cast<int32_t>(count - lo);
  const int32_t step = total + span * base_;
  std::size_t fall = split;
  int32_t peak = 0;
  int32_t c = 0;
  for (std::size_t p = lo + 1; p < count; ++p) {
    c += h[p - 1] * span - step;
    if (c > peak) {
      peak = c;
      fall = p;
    }
  }
  return fall;
}

}  // namespace aa::fw
