#pragma once
// Step detector: tells a sudden drop of the RSL (a slip of the mount) from
// noise, rain fades and wind sway, as fast as the reading's noise and rate
// allow. Integer only, no heap, fixed memory (kCapacity blocks of history).
//
// Input: every new raw reading (not the filtered level), cdBm. Raw readings
// carry independent noise of the rms sigma the supervisor estimates online
// (RslNoise), so every threshold below is an exact function of sigma and the
// window lengths. Readings faster than kMaxBlockHz are averaged in blocks of
// b = ceil(update_hz / kMaxBlockHz) (block noise sigma_b = sigma / sqrt b),
// so the history spans the same time at any rate. A reading taken while the
// mount moves (or after a missed one) restarts the history.
//
// At every new block, for each split m = kMinPost .. post_max(), the windows
// are, newest first: "after", the newest m blocks; the gap, g = ceil(2 tau
// f_b) blocks (the AGC's transient of time constant tau, 86 % settled after
// it); "before", the N = pre_blocks() blocks (1 s) before the gap; "trend",
// the 2N blocks (2 s) before the gap. A step is called at m when all hold:
//   level    "before" and "trend" are levels: each one's least-squares slope
//            within kTrendSigmas of its rms, sigma_b sqrt(12 / (n (n^2 - 1))).
//            A trend is never extrapolated (a line through 1 s of noise
//            carried 0.8 s forward errs by 0.15 dB rms; through a sway's arc
//            by more than the drop): the slow path judges falls on a trend.
//   drop     r = mean(before) - mean(after) >= kDetectSigmas sigma_r,
//            sigma_r = sigma_b sqrt(1/m + 1/N), and r >= D_min (not D_min less
//            some rms: the onset of wind sway drops 0.6 dB and stays a
//            while); and the drop below the trend's line carried to the
//            centre of "after" ((2N + m) / 2 + g blocks on) >= D_min too:
//            a slope under the deadband (a rain cell's gentle start, 20 dB in
//            10 s on a raised cosine) is no drop.
//   shape    "before" fits its line (residual rms <= kFitSigmas sigma_b: wind
//            sway and an accelerating cell bend it) and is straight (its
//            Legendre P2 coefficient within kCurveSigmas of its rms).
//   fast     the fall lies in the gap: mean(before) - mean(gap) >= r f_gap -
//            kGapSigmas sigma_b sqrt(1/g + 1/N), f_gap = 1 - (1/g) sum_k<g q^k
//            the least share of a step the gap's readings show through the
//            AGC (q = e^(-1 / (tau f_b))). A fade at <= R falls R g / (2 f_b)
//            there, a slip most of its drop.
//   stays    unless r exceeds what the fastest fade R can do over the span,
//            R (2N + g + m) / f_b: "after" stays, as a slip's level does and a
//            fade's does not. Its least-squares fall rate, over all m blocks
//            and over the newest slope_min_post() (a ramp that began inside
//            "after"), rises by at most kSlopeSigmas of its rms and falls by
//            at most kFallSigmas (1.5: a rain onset at 2.5 dB/s, 5.7 rms at
//            100 Hz, passed in 2 of 10 sim runs at 3, 1 at 2) beyond the
//            AGC's tail r tail(m), tail(m) the tilt a residual q^(g-1+k) at
//            block k of "after" gives the slope (the fall anywhere in the
//            gap's first block); its oldest third is not above the rest by
//            more than kSlopeSigmas of their difference's rms and the tail. The test needs m >= slope_min_post(): the
//            least m with 2 kSlopeSigmas rms <= R / f_b (a level passes and
//            the fastest fade fails each by kSlopeSigmas, less the tail), or
//            more while a step is still called within kBudgetMs: the longer
//            "after", the surer.
//   Of the splits that pass, the one with the largest r / sigma_r gives the
//   verdict: drop r; when it fell, the change point (the peak of the
//   cumulative sum about the mean) over "before" to "after".
// Fast path: only where the readings tell a building fade from a step. The
// trend's slope rms is sigma_b sqrt(12 / (2N (4N^2 - 1))) per block, 1.22
// sigma / sqrt(f) over 2 s; a 20 dB / 10 s raised-cosine cell shows 0.21 dB/s
// on it as its drop nears D_min. Off unless that is kCellSigmas (5) rms:
// sigma / sqrt(f) <= 0.034 dB / sqrt(Hz), 0.34 dB rms at 100 Hz, 0.19 dB at
// 30 Hz. (Measured at 30 Hz and 0.3 dB rms, 0.055, the cell passed for a
// step in 80 of 100 runs; the after window's slope, rms sigma sqrt(12 /
// (f T^3)) = 0.75 dB/s over T = 0.4 s, cannot help: the cell falls 1.3 dB/s
// then.) Off, fast() is false and no step is called.
// post_max(): the least m with kDetectSigmas sigma_r(m) <= D_min / 2 (a drop
// of D_min then stands 2.5 rms clear), at least 2 slope_min_post(), at most
// kMaxPost; beyond it a step is left to the supervisor's alarm path.
// Detection time: (g + slope_min_post()) / f_b for a drop within a fade's
// reach, at most kBudgetMs where the slope test separates within it (the
// slope's rms over T s is sigma sqrt(12 / (f T^3))): 0.4-0.5 s at 100 Hz and
// 0.3 dB rms, and at 30 Hz and 0.15 dB rms.
//
// Formats and overflow: readings are clamped to [kMinCdbm, kMaxCdbm] (the ADC
// range), kept as int16 cdBm blocks, and judged relative to the newest block,
// |y| <= 10^4 cdB. evaluate() takes each window's sums over its own block
// index t (0 its oldest) once at the first split and then slides or grows
// them one block per split (O(1) each, exact integers): over at most
// kCapacity = 300 blocks, sum y <= 3e6, sum t y <= 9e8, sum t^2 y <= 2.7e11,
// sum y^2 <= 3e10, all in int64 and far inside it; so there is nothing to
// saturate. Drops and rms in Q8 cdB (1/256 cdB), computed in int64, the per-m
// tables stored in int32 (an rms <= sqrt(1.5 x 6.6e12) = 3.2e6 even at the
// largest noise, tails <= 2^16). Block sums of up to 10 readings in int32.
// Divisions go through div_trunc(): the same quotients, in 32 bits where the
// operands fit. evaluate()'s loop keeps sum h (cdBm) and sum t h of its
// windows in int32 (<= 200 blocks of |h| <= 11000: |sum h| <= 2.2e6, |sum t
// h| <= 2.2e8) and takes y = h - base only where a test needs a mean.
#include <array>
#include <cstddef>
#include <cstdint>

namespace aa::fw {

class StepDetector {
 public:
  static constexpr uint32_t kMaxBlockHz = 100;
  static constexpr std::size_t kMinPost = 3;    // a mean of 3: one odd reading moves it a third
  static constexpr std::size_t kMaxPost = 80;   // 2 slope_min_post at kMaxBlockHz and 0.3 dB rms
  static constexpr std::size_t kMinPre = 8;     // a line through fewer has too loose a slope
  static constexpr std::size_t kMaxPre = 100;   // kPreMs at kMaxBlockHz
  static constexpr std::size_t kMaxGap = 20;    // 2 tau of a 0.1 s AGC at kMaxBlockHz
  static constexpr std::size_t kCapacity = 2 * kMaxPre + kMaxGap + kMaxPost;
  static constexpr uint32_t kPreMs = 1000;
  static constexpr uint32_t kBudgetMs = 500;    // the goal: a slip called within 0.5 s
  static constexpr int64_t kDetectSigmas = 5;
  static constexpr int64_t kTrendSigmas = 3;
  static constexpr int64_t kCurveSigmas = 3;
  static constexpr int64_t kGapSigmas = 2;
  static constexpr int64_t kFitSigmasX2 = 3;    // kFitSigmas = 1.5, doubled for integers
  static constexpr int64_t kSlopeSigmasX2 = 6;  // kSlopeSigmas = 3
  static constexpr int64_t kFallSigmasX2 = 3;   // kFallSigmas = 1.5
  // The slope a raised-cosine rain cell of 20 dB in 10 s (curvature pi^2 / 10
  // ~ 1 dB/s^2, the fastest building fade of the envelope) shows on the 2 s
  // trend when its drop across the windows nears D_min (0.77 dB): 0.21 dB/s.
  static constexpr int64_t kCellTrendCdbPerS = 21;
  static constexpr int64_t kCellSigmas = 5;  // kTrendSigmas past the deadband, and 2 more
  static constexpr int32_t kMinCdbm = -11000;
  static constexpr int32_t kMaxCdbm = -1000;

  struct Verdict {
    bool step = false;
    int32_t drop_cdb = 0;   // r of the best split, cdB (> 0: a fall)
    uint32_t ago_ms = 0;    // how long ago it fell: m + g / 2 blocks
  };

  struct Config {
    uint32_t update_hz = 100;               // readings per second, 1 .. 1000
    uint32_t agc_tau_ms = 50;               // the reading's AGC time constant, 0 .. 10000
    int32_t min_drop_cdb = 80;              // D_min, 1 .. 10000
    int32_t max_fade_rate_cdb_per_s = 500;  // the fastest fade, 1 .. 100000
    int32_t noise_cdb = 30;                 // sigma of one reading (floored at 1), 0 .. 10000
  };
  // Out of line: inlined into a large owner's constructor, its 64-bit zeros
  // went through VFP registers on the Cortex-M4.
  StepDetector();
  // false and nothing changed on nonsense. Restarts the history.
  bool configure(const Config& config);
  // A new noise estimate (cheap when it did not change): thresholds follow.
  void set_noise(int32_t noise_cdb);
  // One new raw reading; still: the mount did not move since the last one
  // and none was missed. Not still: the history restarts with this reading.
  void add(int32_t cdbm, bool still);
  void restart();

  // The latest evaluation (after the last completed block).
  const Verdict& verdict() const { return verdict_; }
  std::size_t pre_blocks() const { return pre_; }
  std::size_t gap_blocks() const { return gap_; }
  std::size_t post_max() const { return post_max_; }
  std::size_t slope_min_post() const { return slope_min_post_; }
  // Whether the readings tell a building fade from a step at all (see fast):
  // off, no step is ever called and the supervisor's slow path judges.
  bool fast() const { return fast_; }
  uint32_t block_readings() const { return block_; }
  // Milliseconds per block, rounded.
  uint32_t block_ms() const { return (1000u * block_ + config_.update_hz / 2) / config_.update_hz; }

 private:
  // Sums over a window of n blocks, t = 0 its oldest, y relative to the
  // newest block of the history.
  // Over at most kCapacity blocks: |sum y| <= 3.3e6, |sum t y| <= 5e8 (int32),
  // |sum t^2 y| <= 1e11, sum y^2 <= 3.7e10 (int64), for y relative to the
  // newest block (|y| <= 10^4) and for h itself (cdBm, |h| <= 11000); each
  // update's products (n^2 y <= 1e9) in int32, so an update is a few 32-bit
  // multiplies. Defined here to be inlined: evaluate() runs them per split.
  // A window's straight line: its count, sum y and sum t y.
  struct Line {
    int32_t n = 0;
    int32_t sy = 0, sty = 0;  // sum y, sum t y
    int64_t cxy2() const { return 2 * int64_t{sty} - int64_t{n - 1} * sy; }  // 2 sum (t - mean t) y
    // The block before the window, y_in, joins it and its newest, y_out, leaves.
    void slide_older(int32_t y_in, int32_t y_out) {
      sy -= y_out;
      sty -= (n - 1) * y_out;
      sty += sy;
      sy += y_in;
    }
  };
  struct Sums : Line {
    int64_t stty = 0, syy = 0;  // sum t^2 y, sum y^2
    // The block before the window joins it at t = 0, the others move up one:
    // sum (t + 1) y = sum t y + sum y, sum (t + 1)^2 y = sum t^2 y + 2 sum t y + sum y.
    void add_oldest(int32_t y) {
      stty += 2 * int64_t{sty} + sy;
      sty += sy;
      sy += y;
      syy += y * y;
      ++n;
    }
    void drop_newest(int32_t y) {  // its newest block, y, leaves it
      --n;  // its t
      sy -= y;
      sty -= n * y;
      stty -= n * n * y;
      syy -= y * y;
    }
    void add_newest(int32_t y) {  // the block after the window joins it, t = n
      sy += y;
      sty += n * y;
      stty += n * n * y;
      syy += y * y;
      ++n;
    }
    void drop_oldest(int32_t y) {  // its oldest block leaves, the others move down one
      sy -= y;
      syy -= y * y;
      stty -= 2 * int64_t{sty} - sy;
      sty -= sy;
      --n;
    }
    // These sums over h, for y = h - base: sum y = sum h - n base, sum t y =
    // sum t h - base n (n - 1) / 2, sum t^2 y = sum t^2 h - base (n - 1) n (2n - 1) / 6,
    // sum y^2 = sum h^2 - 2 base sum h + n base^2.
    Sums relative_to(int32_t base) const;
  };
  // Block j of the history (0 the oldest), relative to base_; a window of it
  // is contiguous in the mirrored ring.
  int32_t y(std::size_t j) const { return history_[oldest_ + j] - base_; }
  int32_t blocks_ago(std::size_t k) const { return history_[next_ + kCapacity - 1 - k]; }  // k < count_
  Sums sums(std::size_t lo, std::size_t n) const;  // taken afresh
  void slide_older(Sums& w, std::size_t lo) const;  // [lo, lo + n) to [lo - 1, lo - 1 + n)
  bool is_level(const Line& w) const;
  // The tests of a split on "before" and "trend" alone (level, fit, straight).
  bool windows_pass(const Sums& before, const Sums& trend) const;
  bool is_straight(const Sums& w, int64_t tol_sq) const;
  int64_t straight_tol_sq(int64_t n) const;
  // Lines by value: evaluate() keeps its windows' sums in registers. stays()
  // needs only cxy2, the same whatever the base of y.
  bool stays(Line w, int64_t r_q8, std::size_t m) const;
  // "after" of m blocks, its sum y and that of its oldest m / 3 blocks.
  bool flat_after(int32_t m, int32_t after_sy, int32_t oldest_third_sy, int64_t r_q8) const;
  void push(int32_t block_cdbm);
  void lead(Sums& w, std::size_t len);
  void evaluate();
  std::size_t change_point(std::size_t lo, std::size_t split, int32_t total) const;  // total: sum y over [lo, count_)
  void derive_thresholds();
  void derive_some(std::size_t count);
  int64_t block_variance_q16() const { return sigma_b2_q4_ * 4096; }  // <= 1e8 x 16 x 4096 = 6.6e12

  Config config_{};
  uint32_t block_ = 1;
  int64_t sigma_b2_q4_ = 0;  // block noise variance, Q4 cdB^2
  std::size_t pre_ = kMinPre;
  std::size_t gap_ = 0;
  bool fast_ = false;
  std::size_t budget_post_ = kMinPost;  // the most m that still calls within kBudgetMs
  std::size_t post_max_ = kMinPost;
  std::size_t slope_min_post_ = kMinPost;
  int64_t half_fade_q8_ = 0;   // half the fastest fade's fall per block, Q8 cdB
  int64_t gap_share_q16_ = 0;  // f_gap, Q16
  int64_t sigma_gap_q8_ = 0;   // rms of mean(before) - mean(gap), Q8 cdB
  int64_t straight_tol_before_ = 0, straight_tol_trend_ = 0;  // is_straight()'s bound for N and 2N blocks
  // Per m: the drop's rms, Q8 cdB; the AGC tail's tilt of "after" per cdB of
  // drop, Q16; the rms of the slope of m blocks, Q8 cdB per block.
  // (No initialiser: configure() fills them.)
  std::array<int32_t, kMaxPost + 1> sigma_r_q8_;
  std::array<int32_t, kMaxPost + 1> tail_q16_;
  std::array<int32_t, kMaxPost + 1> slope_sigma_q8_;
  // Per m: the rms of the oldest third's mean less the rest's, Q8 cdB, and
  // the AGC tail's share in it per cdB of drop, Q16.
  std::array<int32_t, kMaxPost + 1> third_sigma_q8_;
  std::array<int32_t, kMaxPost + 1> third_tail_q16_;
  // Per m: the drop test's bound, floor((need N m - 2 N m) / 256) for
  // sum_before y m - sum_after y N (see evaluate()), |.| <= 5e8.
  std::array<int32_t, kMaxPost + 1> drop_bound_;
  std::size_t derived_below_ = kMinPost;  // the rms tables hold m >= this for the noise set
  // derive_some() per block: the tables are done within the 2N + g + kMinPost
  // blocks before the first evaluation after a restart() (1 at 100 Hz).
  std::size_t derive_per_block_ = kMaxPost;

  // Blocks, cdBm (within the ADC range): a ring of kCapacity, each block
  // written twice (slots i and i + kCapacity), so that any kCapacity
  // consecutive blocks lie in order without a wrap.
  std::array<int16_t, 2 * kCapacity> history_{};
  // windows_pass() of the first split's windows at each of the latest
  // cached_windows_ evaluations, bit k of the evaluation k before the last
  // (a shift register). The split m of an evaluation has the windows the first
  // split had m - kMinPost evaluations before, and the tests give the same
  // answer there: they are exact integer functions of the windows'
  // deviations (their slope, residual and curvature), which the newest
  // block, the base of y, does not change. So each window is judged once,
  // not at every split.
  static constexpr std::size_t kWindowBits = 96;  // > kMaxPost - kMinPost
  std::array<uint32_t, kWindowBits / 32> window_pass_bits_{};
  std::size_t cached_windows_ = 0;  // 0 after a restart() or a new noise
  // The first split's (m = kMinPost) "before" and "trend" over h, kept up with
  // each block (O(1)) instead of taken afresh at each evaluate() (O(3N)).
  Sums lead_before_{}, lead_trend_{};
  int32_t base_ = 0;  // set by evaluate(): the newest block, cdBm (y = h - base_)
  std::size_t oldest_ = 0;  // set by evaluate(): the oldest block's slot
  std::size_t next_ = 0;
  std::size_t count_ = 0;
  int32_t block_sum_ = 0;
  uint32_t block_fill_ = 0;
  Verdict verdict_{};
};

}  // namespace aa::fw
