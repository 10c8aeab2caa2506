#pragma once
// Error performance of the simulated link, as the radio's performance
// monitoring shows it: a block-error model driven by the received signal level
// and the ITU-T G.826 (with the G.828 SEP) counters fed once per second.
//
//   BlockErrorModel   RSL -> bit error ratio -> errored blocks in a second
//   G826Counters      seconds -> ES, SES, BBE, UAS, availability, ESR/SESR/BBER
//   LinkQualityMonitor  called every simulator step with the true RSL; returns
//                       one LinkQualityRecord per simulated second
//
// Definitions (G.826 / G.828):
//  - EB  (errored block): a block with one or more bit errors.
//  - ES  (errored second): a second with at least one EB, or a defect.
//  - SES (severely errored second): a second with >= 30 % errored blocks, or a
//        defect. Every SES is also an ES.
//  - BBE (background block error): an EB not inside an SES.
//  - Unavailable time starts at the first of 10 consecutive SES (those 10 s are
//    unavailable, retroactively) and ends at the first of 10 consecutive
//    non-SES (those 10 s are available, retroactively). UAS counts unavailable
//    seconds; ES, SES, BBE (and SEP) are counted in available time only.
//  - ESR = ES / available s, SESR = SES / available s, BBER = BBE / blocks in
//    available seconds that are not SES.
//  - SEP (G.828): a run of 3..9 consecutive SES, ended by a non-SES, in
//    available time.
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "aa/plant/last_call.hpp"

namespace aa::plant {

// The radio and its payload. The defaults are a QPSK 28 MHz link carrying
// 16 Mbit/s of blocks: 2000 blocks/s of 8000 bits. Those sizes sit in the
// block-size ranges of G.826 Table 1 (2000-8000 bits for 5..15 Mbit/s,
// 4000-20000 bits for 15..55 Mbit/s); an STM-1-like payload (VC-4: 8000
// blocks/s of 18792 bits) is also fine. Bigger blocks catch more errors each:
// at a given BER, P(EB) = 1 - (1 - BER)^bits_per_block.
struct LinkQualityParams {
  double rx_threshold_dbm = -85.0;  // [dBm] receiver threshold: RSL at which BER = threshold_ber
  double threshold_ber = 1e-6;      // [1] BER that defines the threshold, 0 < . < 0.5
  // [dB] loss of frame (a defect) when RSL < rx_threshold_dbm - defect_margin_db (>= 0).
  double defect_margin_db = 3.0;
  int bits_per_block = 8000;     // [bit] > 0
  int blocks_per_second = 2000;  // [1/s] > 0
};

// One second of the link as the G.826 counters see it.
struct SecondResult {
  int blocks = 0;          // blocks in the second (>= 0)
  int errored_blocks = 0;  // of those, blocks with at least one bit error (0..blocks)
  bool defect = false;     // a defect (loss of frame/signal) during the second
};

// The BER curve is that of coherent QPSK (Gray coded) in white Gaussian noise,
//   BER = 0.5 erfc(sqrt(Eb/N0)),
// anchored so that BER(rx_threshold_dbm) = threshold_ber (Eb/N0 = 10.53 dB for
// 1e-6), with Eb/N0 following the RSL dB for dB (a fixed noise floor):
//   Eb/N0 [dB] = Eb/N0_threshold [dB] + (RSL - rx_threshold_dbm).
// So BER = 1e-6 at 0 dB margin, 5e-8 at +1 dB, 1e-11 at +3 dB, 2e-51 at
// +10 dB (error free), 1e-5 at -1 dB, 4e-4 at -3 dB (the default defect level)
// and 0.5 far below threshold. With the default blocks: ~16 errored blocks/s
// (an ES every second, BBER 8e-3) at threshold, 0.8/s at +1 dB, 0.02/s at
// +2 dB; >= 30 % errored blocks (SES) from about -1.7 dB.
class BlockErrorModel {
 public:
  // Deterministic for a given seed. Throws std::invalid_argument on params out
  // of range (see LinkQualityParams).
  BlockErrorModel(const LinkQualityParams& params, uint64_t seed);

  // [1] 0.5 erfc(sqrt(ebn0)) for a linear Eb/N0 >= 0 (0.5 at 0).
  static double qpsk_ber(double ebn0_linear);

  // [dB] Eb/N0 at the receiver threshold (10.53 dB for BER 1e-6).
  double threshold_ebn0_db() const { return threshold_ebn0_db_; }
  // [dB] Eb/N0 at this RSL [dBm].
  double ebn0_db(double rsl_dbm) const;
  // [1] Bit error ratio at this RSL [dBm], 0..0.5.
  double ber(double rsl_dbm) const;
  // [1] Probability that a block is errored at this RSL: 1 - (1 - BER)^bits,
  // computed without cancellation (tiny BER stays accurate).
  double block_error_probability(double rsl_dbm) const;
  // Loss of frame: rsl_dbm < rx_threshold_dbm - defect_margin_db.
  bool defect(double rsl_dbm) const;

  // One second at a constant RSL: blocks_per_second blocks; during a defect
  // all of them are errored (the frame is lost), otherwise the errored count
  // is drawn from Binomial(blocks, block_error_probability(mean_rsl_dbm)).
  SecondResult second(double mean_rsl_dbm);
  // One second with a given block error probability (clamped to 0..1), e.g.
  // a time average over a second in which the RSL moved (with p = 1 for the
  // time in defect): errored blocks from Binomial(blocks_per_second, p), one
  // draw (none if p is 0 or 1); `defect` is passed through.
  SecondResult draw(double block_error_probability, bool defect);

  const LinkQualityParams& params() const { return params_; }

 private:
  LinkQualityParams params_;
  double threshold_ebn0_db_;
  std::mt19937_64 rng_;
};

// Counts of a G.826 measurement. Ratios are 0 while their denominator is 0.
struct G826Counts {
  int64_t es = 0;           // [s] errored seconds in available time (SES included)
  int64_t ses = 0;          // [s] severely errored seconds in available time
  int64_t bbe = 0;          // [count] background block errors in available time
  int64_t uas = 0;          // [s] unavailable seconds
  int64_t available_s = 0;  // [s] available seconds
  int64_t sep = 0;          // [count] G.828 severely errored periods (3..9 SES) in available time
  int64_t bber_blocks = 0;  // [count] blocks in available seconds that are not SES (BBER denominator)

  double esr() const;   // [1] es / available_s
  double sesr() const;  // [1] ses / available_s
  double bber() const;  // [1] bbe / bber_blocks
  bool operator==(const G826Counts&) const = default;
};

// Classification of a single second, on its own (before availability).
struct SecondClass {
  bool es = false;
  bool ses = false;
};

// G.826 counters, fed once per second.
//
// When a second's status becomes final: the counters hold back the current
// run of seconds that could still flip the availability state, at most 9 of
// them (pending_seconds() <= 9):
//  - while available: a non-SES is final at once (available). An SES is
//    pending until its run of consecutive SES ends: a non-SES before the 10th
//    makes the run final as available SES; the 10th SES makes all 10 final as
//    unavailable (and the state unavailable).
//  - while unavailable: an SES is final at once (unavailable). A non-SES is
//    pending until its run of consecutive non-SES ends: an SES before the 10th
//    makes the run final as unavailable; the 10th non-SES makes all 10 final as
//    available (their ES and BBE count; the state becomes available).
// So a second is final at the latest 9 s after it was fed. committed() holds
// the final seconds only (monotonic counts); provisional() adds the pending
// seconds as if the state did not change (what flush() would give now; it can
// be corrected retroactively by up to 10 s when a transition is confirmed).
class G826Counters {
 public:
  static constexpr int kTransitionSeconds = 10;  // consecutive (non-)SES for a state change
  static constexpr int kSepMinSes = 3;           // G.828: SEP is 3..9 consecutive SES

  // The pending run never exceeds kTransitionSeconds - 1: held from the start,
  // so a long run's heap does not step up at its first unavailable period.
  G826Counters() { pending_.reserve(kTransitionSeconds); }

  // ES: errored_blocks > 0 or defect. SES: errored_blocks >= 30 % of blocks
  // (exactly: 10 errored >= 3 blocks) or defect. A second with no blocks and no
  // defect is neither. Throws std::invalid_argument on blocks < 0 or
  // errored_blocks outside 0..blocks.
  static SecondClass classify(const SecondResult& s);

  // Feeds the next second; returns its classification. The link starts
  // available. Throws as classify() does (the counters are then unchanged).
  SecondClass add(const SecondResult& s);

  // The state the link is in now (including the latest second): false from the
  // 10th consecutive SES on, true again from the 10th consecutive non-SES on.
  // This is also the provisional availability of the latest second.
  bool available_now() const { return available_; }

  const G826Counts& committed() const { return committed_; }
  G826Counts provisional() const;
  // End of a run: makes the pending seconds final as provisional() counts
  // them and returns the final counts. Seconds fed after a flush start new
  // runs (the state is kept).
  const G826Counts& flush();

  int pending_seconds() const { return static_cast<int>(pending_.size()); }
  int64_t seconds() const { return seconds_; }  // seconds fed
  int64_t final_seconds() const { return seconds_ - pending_seconds(); }

 private:
  struct Pending {
    SecondResult s;
    SecondClass c;
  };
  // Adds a second as available time to `counts`.
  static void count_available(G826Counts& counts, const SecondResult& s, const SecondClass& c);
  // Resolves the pending run into `counts` as if the state persists.
  void resolve_pending(G826Counts& counts) const;

  bool available_ = true;
  G826Counts committed_;
  std::vector<Pending> pending_;
  int64_t seconds_ = 0;
};

// Plain mirror of lcmtypes/link_quality_t.lcm (same field names and types) so
// aa_plant needs no LCM header; the simulator copies it field by field.
struct LinkQualityRecord {
  int64_t utime = 0;               // [us] simulated time at the end of the second
  double rsl_dbm = 0.0;            // [dBm] mean true RSL over the second (time-weighted, in dB)
  double block_error_ratio = 0.0;  // [1] errored blocks / blocks in the second
  int8_t second_es = 0;            // [bool] this second was an ES
  int8_t second_ses = 0;           // [bool] this second was an SES
  int8_t available = 0;            // [bool] this second counts as available time (see counts)
  int32_t es = 0;                  // [s]
  int32_t ses = 0;                 // [s]
  int32_t bbe = 0;                 // [count]
  int32_t uas = 0;                 // [s]
  int32_t available_s = 0;         // [s]
  double esr = 0.0;                // [1]
  double sesr = 0.0;               // [1]
  double bber = 0.0;               // [1]
};

struct LinkQualityMonitorParams {
  // [s] The RSL must stay below the defect level this long without a break
  // before the second is marked with a defect (a radio declares loss of frame
  // after a few ms out of frame); a shorter dip only errors its blocks. 0: any
  // step below the level is a defect. The run carries across seconds.
  double defect_persistence_s = 3e-3;
  // [us] utime of the start of the first second.
  int64_t start_utime = 0;
  // Counts published in the record: the provisional ones (consistent with
  // `available`, which is then available_now(); may be corrected back by up to
  // 10 s at a state change) or the committed ones (final and monotonic, but up
  // to 9 s behind; `available` is still the provisional state of the second).
  bool publish_committed = false;
};

// Per-step front end for the simulator's loop: integrates the true RSL over
// each simulated second and, at the end of each second, draws its errored
// blocks, feeds the G.826 counters and returns the record to publish.
//
// Within a second it accumulates the time-weighted mean RSL [dB] (reported)
// and the time-weighted mean block error probability (what the draw uses, so a
// dip inside a second errors about its share of blocks even if the mean RSL
// looks fine); below the defect level blocks count as errored (p = 1).
class LinkQualityMonitor {
 public:
  // Throws std::invalid_argument on bad params (as BlockErrorModel, or a
  // negative defect_persistence_s).
  LinkQualityMonitor(const LinkQualityParams& params, uint64_t seed,
                     const LinkQualityMonitorParams& monitor = {});

  // Advances by dt_s [s] (>= 0, finite) with the true RSL [dBm] held over the
  // step. Returns a record when a second ends in this step (a step across a
  // second boundary is split between the two seconds). A step spanning
  // several seconds closes all of them (all are counted) and returns the
  // record of the last one. Throws std::invalid_argument on a bad dt_s.
  std::optional<LinkQualityRecord> step(double dt_s, double rsl_true_dbm);

  // Ends the run: the final counts (the partial second in progress is dropped).
  const G826Counts& flush() { return counters_.flush(); }

  const G826Counters& counters() const { return counters_; }
  const BlockErrorModel& model() const { return model_; }
  const LinkQualityMonitorParams& monitor_params() const { return monitor_; }

 private:
  void accumulate(double dt_s, double rsl_dbm);
  LinkQualityRecord close_second();

  BlockErrorModel model_;
  LinkQualityMonitorParams monitor_;
  G826Counters counters_;
  int64_t seconds_closed_ = 0;
  double in_second_s_ = 0.0;   // [s] time accumulated in the current second
  double rsl_time_sum_ = 0.0;  // [dBm s]
  double p_time_sum_ = 0.0;    // [s] integral of the block error probability
  LastCall<1, double> block_error_;  // RSL -> block error probability (pow, erfc, log1p; at rest it repeats)
  double below_run_s_ = 0.0;   // [s] current run below the defect level
  bool defect_in_second_ = false;
};

}  // namespace aa::plant
