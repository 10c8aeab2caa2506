#include "aa/fw/step_detector.hpp"

#include <algorithm>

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
    tail_q16_[mi] = std::max<int64_t>(sum_q30 * 6 / spread12(m) >> 14, 0);
    // The oldest third's share of the tail: q^(g-1) (1/k) sum_i<k q^i.
    const int64_t k = m / 3;
    int64_t third_q30 = 0;
    qk_q30 = first_q30;
    for (int64_t i = 0; i < k; ++i) {
      third_q30 += qk_q30;
      qk_q30 = qk_q30 * q_q30 >> 30;
    }
    third_tail_q16_[mi] = third_q30 / k >> 14;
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

void StepDetector::derive_thresholds() {
  const int64_t n = static_cast<int64_t>(pre_);
  const int64_t n2 = 2 * n;
  const int64_t g = static_cast<int64_t>(gap_);
  const int64_t sigma_b2_q16 = sigma_b2_q4_ * 4096;  // <= 1e8 x 16 x 4096 = 6.6e12
  sigma_gap_q8_ = g == 0 ? 0 : sqrt_q(sigma_b2_q16 / g + sigma_b2_q16 / n);
  // Half the fastest fade's slope, Q8 cdB per block: R b / (2 update_hz).
  half_fade_q8_ = int64_t{config_.max_fade_rate_cdb_per_s} * block_ * 128 / config_.update_hz;
  post_max_ = kMaxPost;
  std::size_t separating = kMaxPost;  // the least m whose slope tells the fastest fade from a level
  bool sized = false;
  for (std::size_t mi = kMaxPost; mi >= kMinPost; --mi) {
    const int64_t m = static_cast<int64_t>(mi);
    sigma_r_q8_[mi] = sqrt_q(sigma_b2_q16 / m + sigma_b2_q16 / n);
    // The slope of m blocks: var = 12 sigma_b^2 / (m (m^2 - 1)).
    slope_sigma_q8_[mi] = sqrt_q(sigma_b2_q16 * 12 / spread12(m));
    third_sigma_q8_[mi] = sqrt_q(sigma_b2_q16 / (m / 3) + sigma_b2_q16 / (m - m / 3));
    if (kSlopeSigmasX2 * slope_sigma_q8_[mi] <= half_fade_q8_ * 2) separating = mi;
  }
  for (std::size_t mi = kMinPost; mi <= kMaxPost && !sized; ++mi) {
    // post_max: the first m with kDetectSigmas sigma_r <= D_min / 2.
    if (kDetectSigmas * sigma_r_q8_[mi] * 2 <= int64_t{config_.min_drop_cdb} * 256) {
      post_max_ = mi;
      sized = true;
    }
  }
  slope_min_post_ = std::min(std::max(separating, budget_post_), kMaxPost);
  // Fades told apart: the trend's slope rms, sigma_b sqrt(12 / (2N (4N^2 - 1)))
  // per block, times kCellSigmas, within kCellTrendCdbPerS / f_b:
  // 12 kCellSigmas^2 sigma_b^2 f_b^2 <= kCellTrendCdbPerS^2 spread(2N).
  const int64_t k = kCellSigmas;
  const int64_t f_b = static_cast<int64_t>(config_.update_hz / block_);
  fast_ = 12 * k * k * sigma_b2_q4_ * f_b * f_b <= 16 * kCellTrendCdbPerS * kCellTrendCdbPerS * spread12(n2);
  // Long enough for the slope test to judge a step for as many blocks again.
  post_max_ = std::min(std::max(post_max_, 2 * slope_min_post_), kMaxPost);
}

void StepDetector::restart() {
  next_ = 0;
  count_ = 0;
  pushed_ = 0;
  q_h_[0] = q_kh_[0] = q_kkh_[0] = q_hh_[0] = 0;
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
  if (pushed_ >= kRenumberBlocks) renumber();
  history_[next_] = block_cdbm;
  next_ = (next_ + 1) % kCapacity;
  if (count_ < kCapacity) ++count_;
  append_prefix(block_cdbm);
}

void StepDetector::append_prefix(int32_t block_cdbm) {
  const std::size_t at = pushed_ % kRing;
  const std::size_t to = (pushed_ + 1) % kRing;
  const int64_t h = block_cdbm;
  const int64_t k = pushed_;
  q_h_[to] = q_h_[at] + h;
  q_kh_[to] = q_kh_[at] + k * h;
  q_kkh_[to] = q_kkh_[at] + k * k * h;
  q_hh_[to] = q_hh_[at] + h * h;
  ++pushed_;
}

// Block numbers restart at the oldest block of the history, before K^2 h
// could overflow.
void StepDetector::renumber() {
  const std::size_t oldest = (next_ + kCapacity - count_) % kCapacity;
  pushed_ = 0;
  q_h_[0] = q_kh_[0] = q_kkh_[0] = q_hh_[0] = 0;
  for (std::size_t j = 0; j < count_; ++j) append_prefix(history_[(oldest + j) % kCapacity]);
}

// The prefix entry of relative block lo (0 .. count_), without a division:
// first_ is the oldest block's entry (evaluate() sets it).
std::size_t StepDetector::entry(std::size_t lo) const {
  const std::size_t i = first_ + lo;
  return i >= kRing ? i - kRing : i;
}

// With K = off + j (off: the oldest block's number) and y = h - base:
//   sum y = S_h - n base, sum j y = (S_Kh - off S_h) - base sum j,
//   sum j^2 y = (S_KKh - 2 off S_Kh + off^2 S_h) - base sum j^2,
//   sum y^2 = S_hh - 2 base S_h + n base^2.
// All integers: equal to the sums taken over y directly.
StepDetector::Sums StepDetector::sums(std::size_t lo, std::size_t n) const {
  const std::size_t a = entry(lo), b = entry(lo + n);
  const int64_t off = static_cast<int64_t>(pushed_) - static_cast<int64_t>(count_);
  const int64_t s_h = q_h_[b] - q_h_[a];
  const int64_t s_kh = q_kh_[b] - q_kh_[a];
  const int64_t s_kkh = q_kkh_[b] - q_kkh_[a];
  const int64_t nn = static_cast<int64_t>(n);
  const int64_t l = static_cast<int64_t>(lo);
  const auto squares_below = [](int64_t x) { return (x - 1) * x * (2 * x - 1) / 6; };  // sum j^2, j < x
  const int64_t sum_j = nn * l + nn * (nn - 1) / 2;
  const int64_t sum_jj = squares_below(l + nn) - squares_below(l);
  return {s_h - nn * base_, (s_kh - off * s_h) - base_ * sum_j,
          (s_kkh - 2 * off * s_kh + off * off * s_h) - base_ * sum_jj,
          (q_hh_[b] - q_hh_[a]) - 2 * base_ * s_h + nn * base_ * base_};
}

int64_t StepDetector::sum_y(std::size_t lo, std::size_t n) const {
  return q_h_[entry(lo + n)] - q_h_[entry(lo)] - static_cast<int64_t>(n) * base_;
}

// sum y and sum j y only, as sums() takes them.
StepDetector::Window StepDetector::window(std::size_t lo, std::size_t n) const {
  const std::size_t a = entry(lo), b = entry(lo + n);
  const int64_t off = static_cast<int64_t>(pushed_) - static_cast<int64_t>(count_);
  const int64_t s_h = q_h_[b] - q_h_[a];
  const int64_t nn = static_cast<int64_t>(n);
  const int64_t l = static_cast<int64_t>(lo);
  const int64_t sy = s_h - nn * base_;
  const int64_t sjy = (q_kh_[b] - q_kh_[a] - off * s_h) - base_ * (nn * l + nn * (nn - 1) / 2);
  return {nn, sy, 2 * sjy - (2 * l + nn - 1) * sy};
}

// A level: the slope's significance, s^2 Sxx = 3 cxy2^2 / spread, within
// kTrendSigmas^2 sigma_b^2 (Q4: x16).
bool StepDetector::is_level(const Window& w) const {
  return 3 * w.cxy2 * w.cxy2 * 16 <= kTrendSigmas * kTrendSigmas * sigma_b2_q4_ * spread12(w.n);
}

// A level that stays: its least-squares fall rate, -6 cxy2 / spread, rises
// no more than kSlopeSigmas of its rms and falls no more than kFallSigmas
// beyond the AGC's tail after a drop r (a missed call is made a block later;
// a fade taken for a step costs a peak).
bool StepDetector::stays(const Window& w, int64_t r_q8, std::size_t m) const {
  const int64_t fall_q8 = -6 * 256 * w.cxy2 / spread12(w.n);
  return fall_q8 >= -kSlopeSigmasX2 * slope_sigma_q8_[m] / 2 &&
         fall_q8 <= kFallSigmasX2 * slope_sigma_q8_[m] / 2 + (r_q8 * tail_q16_[m] >> 16);
}

// Straight: |12 sum P2 y| <= kCurveSigmas 12 sigma_b sqrt(sum P2^2), with
// 12 sum P2 y = 3 sum u^2 y - (n^2 - 1) sum y, u = 2 j - c, c = 2 lo + n - 1,
// and sum P2^2 = n (n^2 - 1) (n^2 - 4) / 180.
bool StepDetector::is_straight(std::size_t lo, std::size_t n) const {
  const int64_t nn = static_cast<int64_t>(n);
  const int64_t c = 2 * static_cast<int64_t>(lo) + nn - 1;
  const Sums w = sums(lo, n);
  const int64_t sy = w.sy, sjy = w.sjy, sjjy = w.sjjy;
  const int64_t p2y12 = 3 * (4 * sjjy - 4 * c * sjy + c * c * sy) - (nn * nn - 1) * sy;  // |.| <= 1e12
  const int64_t p2y12_sq = (p2y12 / 16) * (p2y12 / 16);  // < 4e21 / 256: int64
  // (12 kCurveSigmas)^2 sigma_b^2 sum P2^2, over 256 (the /16 above).
  const int64_t tol_sq = 144 * kCurveSigmas * kCurveSigmas * sigma_b2_q4_ / 16 * (spread12(nn) * (nn * nn - 4) / 180) / 256;
  return p2y12_sq <= tol_sq;
}

// The oldest third of "after" (k = m / 3 blocks) against the rest: their
// means within kSlopeSigmas of the difference's rms, sigma_b sqrt(1/k +
// 1/(m - k)), either way, beyond the AGC's tail after a drop r:
// r q^(g-1) (1/k) sum_i<k q^i at most.
bool StepDetector::flat_after(std::size_t count, std::size_t m, int64_t r_q8) const {
  const std::size_t k = m / 3;
  const Window oldest = window(count - m, k);
  const Window rest = window(count - m + k, m - k);
  const int64_t d_q8 = oldest.sy * 256 / oldest.n - rest.sy * 256 / rest.n;
  const int64_t tol_q8 = kSlopeSigmasX2 * third_sigma_q8_[m] / 2;
  return d_q8 >= -tol_q8 && d_q8 <= tol_q8 + (r_q8 * third_tail_q16_[m] >> 16);
}

void StepDetector::evaluate() {
  verdict_ = {};
  if (!fast_) return;
  const std::size_t count = count_;
  const std::size_t n_pre = pre_;
  const std::size_t gap = gap_;
  if (count < 2 * n_pre + gap + kMinPost) return;
  base_ = history_[(next_ + kCapacity - 1) % kCapacity];
  first_ = (pushed_ - count_) % kRing;
  const int64_t n = static_cast<int64_t>(n_pre);
  const int64_t spread_b = spread12(n);
  // The fastest fade's fall per block, R / f_b, Q8 cdB: over the whole span
  // (2N + g + m blocks) a fade falls no more than that many times it.
  const int64_t fade_step_q8 = 2 * half_fade_q8_;
  const int64_t d_min_q8 = int64_t{config_.min_drop_cdb} * 256;
  const Window newest = window(count - slope_min_post_, slope_min_post_);
  int64_t best_r_q8 = 0, best_sigma_q8 = 1;
  std::size_t best_m = 0;
  const std::size_t last_m = std::min(post_max_, count - 2 * n_pre - gap);
  for (std::size_t m = kMinPost; m <= last_m; ++m) {
    const int64_t mm = static_cast<int64_t>(m);
    const std::size_t lo_b = count - m - gap - n_pre;
    const int64_t sigma_q8 = sigma_r_q8_[m];
    // The drop test below first, bounded without a division (most splits
    // fail it): r_q8 = trunc(A / N) - trunc(B / m) < A / N - B / m + 2, so
    // where that bound is short of the threshold, r_q8 is too.
    const int64_t need_q8 = std::max(kDetectSigmas * sigma_q8, d_min_q8);
    if (sum_y(lo_b, n_pre) * 256 * mm - sum_y(count - m, m) * 256 * n + 2 * n * mm <= need_q8 * n * mm) continue;
    const Window after = window(count - m, m);
    const Window before = window(lo_b, n_pre);
    const Window trend = window(lo_b - n_pre, 2 * n_pre);
    if (!is_level(before) || !is_level(trend)) continue;
    const int64_t r_q8 = before.sy * 256 / n - after.sy * 256 / mm;
    // Below the trend's line at the centre of "after": its level plus s h,
    // s h = 3 cxy2 (2N + m + 2g) / spread(2N).
    const int64_t r_trend_q8 = trend.sy * 256 / trend.n +
                               3 * trend.cxy2 * (trend.n + mm + 2 * static_cast<int64_t>(gap)) * 256 / spread12(trend.n) -
                               after.sy * 256 / mm;
    if (r_q8 < kDetectSigmas * sigma_q8 || r_q8 < d_min_q8 || r_trend_q8 < d_min_q8) {
      continue;
    }
    // "before" fits its line: SSR = Syy - Sy^2 / N - 3 cxy2^2 / spread <= kFitSigmas^2 sigma_b^2 (N - 2).
    const int64_t syy = sums(lo_b, n_pre).syy;
    const int64_t ssr = syy - before.sy * before.sy / n - 3 * before.cxy2 * before.cxy2 / spread_b;
    if (ssr * 4 * 16 > kFitSigmasX2 * kFitSigmasX2 * sigma_b2_q4_ * (n - 2)) continue;
    // "before" and "trend" are straight: their Legendre P2 coefficients.
    if (!is_straight(lo_b, n_pre) || !is_straight(lo_b - n_pre, 2 * n_pre)) continue;
    // The fall lies in the gap: mean(before) - mean(gap) >= r f_gap - kGapSigmas sigma_gap.
    if (gap > 0) {
      const Window in_gap = window(count - m - gap, gap);
      const int64_t gap_fall_q8 = before.sy * 256 / n - in_gap.sy * 256 / in_gap.n;
      if (gap_fall_q8 < (r_q8 * gap_share_q16_ >> 16) - kGapSigmas * sigma_gap_q8_) continue;
    }
    // Within what a fade can do, "after" stays, all of it and its newest
    // part; its oldest third is not above the rest (the fall inside "after").
    if (r_q8 <= fade_step_q8 * (2 * n + static_cast<int64_t>(gap) + mm) &&
        (m < slope_min_post_ || !stays(after, r_q8, m) || !stays(newest, r_q8, slope_min_post_) ||
         !flat_after(count, m, r_q8))) {
      continue;
    }
    // The largest r / sigma_r of the splits that pass.
    if (r_q8 * best_sigma_q8 > best_r_q8 * sigma_q8) {
      best_r_q8 = r_q8;
      best_sigma_q8 = sigma_q8;
      best_m = m;
    }
  }
  if (best_m == 0) return;
  verdict_.step = true;
  verdict_.drop_cdb = static_cast<int32_t>(std::min<int64_t>(best_r_q8 / 256, 100000));
  // When it fell: where the cumulative sum of "before" to "after" about their
  // mean peaks, C_p = sum_{lo<=j<p} y_j - (p - lo) mean (the change point's
  // least-squares estimate; the split only bounds it, and a split that
  // holds the fall inside "after" passes too).
  const std::size_t lo = count - best_m - gap - n_pre;
  const int64_t span = static_cast<int64_t>(count - lo);
  const int64_t total = sum_y(lo, count - lo);
  std::size_t fall = count - best_m;
  int64_t peak = 0;
  for (std::size_t p = lo + 1; p < count; ++p) {
    const int64_t c = sum_y(lo, p - lo) * span - static_cast<int64_t>(p - lo) * total;  // span x C_p
    if (c > peak) {
      peak = c;
      fall = p;
    }
  }
  verdict_.ago_ms = static_cast<uint32_t>((count - fall) * block_ * 1000 / config_.update_hz);
}

}  // namespace aa::fw
