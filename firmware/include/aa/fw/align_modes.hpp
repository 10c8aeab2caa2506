#pragma once
// The alignment supervisor's modes, one class each (after ArduPilot's
// AntennaTracker/mode.h): enter() sets the mode's own sub-state, on_sample()
// sees each raw reading of the tick, update() runs once per tick after them.
// A mode changes mode through ModeSwitch (the supervisor), giving the reason
// once; what two modes share lives in AlignContext. What each mode does is
// in alignment.hpp's overview and docs/alignment.md.
#include <cstdint>

#include "aa/fw/align_context.hpp"
#include "aa/fw/align_profile.hpp"
#include "aa/fw/align_sweep.hpp"
#include "aa/fw/align_types.hpp"
#include "aa/fw/reasons.hpp"
#include "aa/fw/step_detector.hpp"

namespace aa::fw {

// The transitions a mode may ask for; the supervisor implements them (and a
// test may, to see what a mode asks).
class ModeSwitch {
 public:
  virtual void to_monitor(AlignReason reason) = 0;
  virtual void to_verify(VerifyFor why, AlignReason reason) = 0;
  virtual void to_peak(AlignReason reason) = 0;
  // resume: the rows, the pass, the budget and the best of the search go on.
  virtual void to_acquire(bool resume, AlignReason reason) = 0;
  virtual void to_parked(AlignReason reason) = 0;

 protected:
  ~ModeSwitch() = default;  // never deleted through this interface (no operator delete in the image)
};

class SupervisorMode {
 public:
  SupervisorMode(AlignContext& ctx, ModeSwitch& next) : ctx_(ctx), next_(next) {}
  virtual AlignMode id() const = 0;
  // A reading popped this tick, before update().
  virtual void on_sample(const AlignSample& /*sample*/) {}
  virtual void update() = 0;

 protected:
  ~SupervisorMode() = default;
  // The alignment ended on the main beam: the position is stored, back to monitor.
  void finish_alignment(AlignReason reason);
  // The mount is on its own peak with the level measured there: a new
  // reference (commissioning, or the link back at it), or a loss that lies
  // beyond this mount (a fade; after a sudden drop, the far end).
  // probed: a probe showed the mount on its peak (only then may commissioning
  // take a level below the plan).
  void conclude_on_peak(int32_t level_cdbm, bool probed, AlignReason at_reference, AlignReason fade,
                        AlignReason beyond_reason);

  AlignContext& ctx_;
  ModeSwitch& next_;
};

// Watching: a step (StepDetector's fast path, or the slow rule on the level
// history) or a sustained drop below the reference starts an alignment, as
// does a small loss that stays (the touch-up); the reference follows the link
// up; the first position at plan is stored.
class MonitorMode final : public SupervisorMode {
 public:
  using SupervisorMode::SupervisorMode;
  AlignMode id() const override { return AlignMode::monitor; }
  // The step detector from the context's configuration; false if it refuses it.
  bool configure();
  void enter();
  void on_sample(const AlignSample& sample) override;
  void update() override;
  // A far-end radio's restart: off the air about a minute, read at the floor
  // as a slip past the sidelobes is (relook_at_floor()).
  static constexpr uint32_t kFarEndRestartS = 60;

 private:
  bool step_detected(int32_t& before_cdbm) const;
  // The fast path: the StepDetector called a step on the raw readings and the
  // filtered level is the alarm margin below the level before it fell.
  bool fast_step_detected(int32_t& before_cdbm) const;  // before_cdbm: the level before it, when true
  bool fall_settled() const;
  // Over the same 5 s windows: true once the level has sat below the
  // reference by the touch-up margin for kTouchUpWindows of them in a row.
  void ratchet_reference(bool& touch_up_due);
  // What started the alignment, for the modes that follow: a sudden drop (the
  // level before it kept as the fade level in a judged fade), or far below
  // the reference just after a start.
  void note_trigger(bool sudden, bool far_below, int32_t before_cdbm);
  bool level_falling() const;  // by more than the level band (AlignContext) over the last 2 s
  bool level_settled() const;  // moved by at most the level band over the last 2 s and 4 s
  // A spoiled probe's re-look pending with the level in the floor's band:
  // whether it goes now, and why (AlignReason::none: it waits).
  AlignReason relook_at_floor() const;

  static constexpr uint32_t kCommissionS = 10;
  // A loss under the alarm margin (0.8 dB) that stays: the service goal is
  // 0.5 dB, so a level 0.4 dB under the reference for a minute, beyond the
  // noise of the windows' means, is probed for mispointing (the slope probe
  // costs 0.05 dB and tells a fade; on the peak it measures the reference).
  static constexpr int64_t kTouchUpCdb = 40;
  static constexpr uint32_t kTouchUpWindows = 12;       // at plan this long with nothing stored: store it
  static constexpr int64_t kTrendDeadbandCdb = 20;   // a trend under 0.2 dB/s is none

  // Fed every raw reading with the mount still; restarted on entry and on a
  // missed or railed reading.
  StepDetector step_detector_;
  // The reference follows the level up: a link steadily above it (the plan was
  // low, or the rain that lowered the measured reference has gone).
  uint32_t above_reference_ticks_ = 0;       // into the current 5 s window
  int64_t above_reference_sum_cdbm_ = 0;     // of the filtered level over it (|.| < 2^31 x 11000)
  uint32_t above_reference_first_sample_ = 0;  // the monitor's sample count when it began
  uint32_t below_reference_windows_ = 0;     // windows in a row under the reference by the touch-up margin
};

// Probes where the mount points: slope probes after a slow drop, shape probes
// (0, +-d, +-2d) after a sudden deep drop, a restart far below the reference or
// a peak that ended far below it.
class VerifyMode final : public SupervisorMode {
 public:
  using SupervisorMode::SupervisorMode;
  AlignMode id() const override { return AlignMode::verify; }
  void enter(VerifyFor why);
  void update() override;

 private:
  enum class Stage : uint8_t {
    start, centre, plus, minus, plus_again, minus_far, plus_far, back, judge,
    cross_plus, cross_minus, cross_back,  // the diagonal pair (cross_probe())
  };
  // What a shape probe found on one axis.
  // link_at_risk: a dwell beside the mount took the link down, by no more
  // than the main beam could have (judge_cut()): no verdict that keeps it up.
  enum class Shape : uint8_t { on_peak, mispointed, not_main_beam, level_moved, below_range, link_at_risk };
  // Which dwell away from the centre read the link down (guard_side()).
  enum class Cut : uint8_t { none, inner, outer, cross, slope };

  void update_slope_probe();
  void update_shape_probe();
  Shape judge_shape() const;
  Shape judge_inner_pair() const;  // dwells 0, 1, 2 and the centre again only (the outer pair skipped)
  int32_t near_drop_cdb() const;   // this pass's drop at +-d, as its judge measured it
  void act_on(Shape shape);        // a pass's (or the diagonal pair's) verdict
  int32_t cross_offset_mdeg() const;  // a = d / 2, on both axes
  uint32_t cross_samples() const;     // readings per diagonal dwell
  void begin_cross_probe();
  void update_cross_probe();
  Shape judge_cross() const;
  bool near_drop_rules_out_main_beam() const;
  bool outer_pair_risks_link() const;
  void move_axis(int32_t q_mdeg);  // axis_ to q, then a dwell
  void move_both(int32_t q1_mdeg, int32_t q2_mdeg);  // both joints (the diagonal pair), then a dwell
  void note_dwell(int32_t average_cdbm);  // each dwell's mean, in order
  void relook_after_level_moved();  // the level's own change spoiled the probe: once more when it settles
  void note_slip_during_probe();  // a fall no fade explains came mid-probe: the beam may have left
  int32_t probe_explains_cdb() const;  // a fall the probe's positions and the lobe's skirt explain
  // With the link up at the centre (centre_cdbm), a dwell away from it whose
  // readings show the link down ends at once: true, the cut noted.
  bool side_took_link_down(int32_t centre_cdbm, Cut cut, int32_t sign);
  // How far the centre's level (cdBm) lay above the threshold, less one
  // reading's noise: the least the cut side dropped.
  int32_t cut_drop_shown_cdb(int32_t centre_cdbm) const;
  Shape judge_cut() const;  // a shape probe's pass cut short at +-d or +-2d
  void conclude_link_at_risk();

  // A null is crossed in less (AcquireMode's guard); a dwell stays longer.
  static constexpr uint32_t kLinkDownCutMs = 100;

  VerifyFor why_ = VerifyFor::slow_drop;
  Stage stage_ = Stage::start;
  Dwell dwell_;
  bool second_pass_ = false;   // probing the second axis
  hal::Axis axis_ = hal::Axis::q1;
  int32_t origin_mdeg_ = 0;
  int32_t start_level_cdbm_ = 0;        // filtered level when the probe began
  int32_t plus_cdbm_ = 0;               // slope probe: the mean at +d
  int32_t minus_cdbm_ = 0;              // and at -d
  int32_t slope_cdb_per_deg_[2] = {0, 0};
  int32_t levels_cdbm_[6] = {};         // shape probe, in order: 0, +d, -d, +2d, -2d, 0
  bool inner_only_ = false;             // the outer pair skipped: ruled out by the inner one, or a risk to the link
  bool bounded_ = false;                // a mean of this probe read below the detector's range
  bool fell_suddenly_ = false;          // two dwells in a row fell by more than a fade and the probe explain
  bool has_last_dwell_ = false;
  int64_t highest_faded_cdbm_ = 0;      // the most of a dwell's mean + R t (note_dwell())
  bool inner_judged_ = false;           // a pass of this probe was judged on its inner pair alone
  bool cross_checked_ = false;          // the diagonal pair has confirmed the beam's symmetry
  int32_t centre_q_mdeg_[2] = {0, 0};   // both joints where the probe began
  int32_t pass_near_drop_cdb_[2] = {0, 0};  // each pass's drop at +-d
  int32_t cross_cdbm_[3] = {};          // the diagonal pair: (+a, +a), (-a, -a), the centre again
  Cut cut_ = Cut::none;                 // this pass (or the diagonal pair) was cut short where the link went down
  int32_t cut_sign_ = 1;                // on the side of the offset's sign
  uint32_t down_ticks_ = 0;             // ticks in a row a side has read below the threshold
  void conclude_below_range();
};

// Per axis (the connected one first, so the relay switches once): a sweep
// sampled while moving, the known-curvature fit, a move to the fitted peak;
// rounds while the level still improves.
class PeakMode final : public SupervisorMode {
 public:
  using SupervisorMode::SupervisorMode;
  AlignMode id() const override { return AlignMode::peak; }
  void enter();
  void on_sample(const AlignSample& sample) override;
  void update() override;

 private:
  enum class Stage : uint8_t {
    to_sweep_start,  // to the near end of a sweep centred where the axis is
    at_sweep_start,  // there: the sweep starts
    sweeping,        // sampling; then to the fitted peak
    at_axis_peak,    // on along this axis, the other axis, or judge the round
    judge_round,     // the round's level, averaged
    back_to_best,    // a round that lost level returns to the best reading
  };
  void update_sweep_start();
  void update_sweeping();
  void update_at_axis_peak();
  void judge_round();
  int32_t offset_for_drop_mdeg(int32_t drop_cdb) const;
  bool fit_is_significant(const PeakEstimate& e, int32_t offset_mdeg) const;

  // A drop this small: within 0.14 beamwidth of the peak (12 x 0.14^2 = 0.25 dB),
  // half the service goal (0.5 dB): an axis is left alone only then.
  static constexpr int32_t kNothingToGainCdb = 25;
  static constexpr int32_t kSweepMarginMdeg = 300;  // a first sweep reaches this far past the offset the drop implies
  static constexpr int32_t kMinSweepMdeg = 450;     // enough span for the fit (a third of it) above the noise
  static constexpr uint32_t kMaxAxisSweeps = 3;     // per axis and round, while the peak lies beyond reach
  static constexpr int32_t kLevelNoiseCdb = 30;  // 2 rms of a round's mean (derive(): level_samples for 0.15 dB)

  Stage stage_ = Stage::to_sweep_start;
  Dwell dwell_;
  Sweep sweep_;
  hal::Axis axis_ = hal::Axis::q1;
  int32_t origin_mdeg_ = 0;                // where the sweep began
  int32_t sweep_center_mdeg_ = 0;
  int32_t sweep_width_mdeg_ = 0;
  bool second_axis_ = false;               // this round has done its first axis
  bool peak_beyond_[2] = {false, false};   // the last fit of the axis lay beyond the sweep's reach
  uint32_t axis_sweeps_ = 0;               // sweeps of axis_ since the round turned to it
  bool may_reverse_ = false;               // this sweep may still turn if it heads downhill
  bool refining_ = false;                  // this sweep refines, centred where the last round left the axis
  bool swept_ = false;                     // this peak has swept (a round that skipped them judged one dwell)
  uint32_t round_ = 0;
  int32_t round_start_cdbm_ = 0;
  int32_t fitted_peak_cdbm_ = 0;
};

// Search guided by the sidelobes: the reading sees the rings of sidelobes
// far beyond the main lobe, so rows along the fast horizontal axis are
// spaced by the width of the region where they rise above the background
// (not by half a beamwidth), in order of their distance from the last good
// position. A row that crosses the region gives a chord whose middle is its
// closest approach to the beam; a line through it along the other axis gives
// the beam's other coordinate, and so on, until the main beam is seen.
// Rows missed on a pattern whose sidelobes fall faster than the model are
// filled in at half the spacing, down to half a beamwidth.
class AcquireMode final : public SupervisorMode {
 public:
  using SupervisorMode::SupervisorMode;
  AlignMode id() const override { return AlignMode::acquire; }
  void enter(bool resume);
  void on_sample(const AlignSample& sample) override;
  void update() override;
  uint32_t search_legs() const { return search_legs_; }
  // The spacing of the rows the search has chosen, mdeg (0 before row 0 ended).
  int32_t row_spacing_mdeg() const { return spacing_mdeg_; }

 private:
  enum class Stage : uint8_t { next_row, to_line, sweeping, braking, to_detection };
  void update_next_row();
  // A row along q1 at elevation el over the search's width; start_row: the
  // row through where the search (or its guarded resumption) began.
  void begin_row(int32_t el, bool start_row);
  void update_to_line();
  void update_sweeping();
  void end_line(const LineProfile::Chord& chord);
  int32_t gap_mdeg() const;
  // Begins a line along axis through (q1, q2) = at, over [low, high] on it.
  void start_line(hal::Axis axis, const int32_t (&at_mdeg)[2], int32_t low_mdeg, int32_t high_mdeg);
  void sweep_leg(bool to_high);
  int32_t line_rate_mdeg_s() const;
  // Within within_mdeg of the rejected candidate on both axes.
  bool near_rejected(const int32_t (&q_mdeg)[2], int32_t within_mdeg) const;
  // The level a chord is taken above: the background plus the rise its
  // readings show above noise; with the link up, no lower than where it is up.
  int32_t edge_cdbm() const;
  // How far from the beam its sidelobes rise above the background by the
  // edge's rise (docs/alignment.md, "Acquire"), mdeg.
  int32_t sidelobe_reach_mdeg() const;
  // Gives up: parks where the best reading was, if it beat where the search
  // began by more than the noise of a best-of-many, else where it began.
  void park(AlignReason reason);
  // A search that began with the link up first looks where it stays up (as
  // does a resumed one's row through where the link is up).
  bool guarded() const { return local_row_ != LocalRow::none || (link_up_search_ && !unguarded_); }
  bool link_up_now() const;

  static constexpr uint32_t kLinkUpCrossingMs = 100;  // a null is crossed in less at row speed; a dead region is not
  static constexpr uint32_t kLinkUpBrakeMs = 300;     // a row's end costs at most this much outage to brake
  static constexpr uint32_t kMaxClimbLines = 4;       // lines through one chord's middle before the rows go on
  static constexpr int64_t kReadingsPerReach = 8;     // a row reads the region at least this often per reach
  static constexpr int32_t kEdgeRiseCdb = 300;        // a chord's level above the background, before the noise's share
  static constexpr int64_t kEnvelopeAtHpbwCdb = 1400;  // the sidelobe envelope's model at r = 1: -14 dB (sidelobe_reach_mdeg)
  static constexpr int64_t kReachPerDbQ16 = 68624;    // 10^(1 / 50) in Q16.16: the model's r per dB of depth
  static constexpr int64_t kMaxReachHpbw = 256;       // the loop's bound (F.699's sidelobe region ends at 48 deg anyway)
  static constexpr int32_t kMaxReachMdeg = 48000;

  Stage stage_ = Stage::next_row;
  LineProfile profile_;
  hal::Axis line_axis_ = hal::Axis::q1;
  int32_t line_at_mdeg_[2] = {0, 0};  // where the line began (its fixed coordinate, its middle)
  int32_t line_low_mdeg_ = 0;
  int32_t line_high_mdeg_ = 0;
  bool leg_to_high_ = true;
  uint32_t legs_ = 0;               // legs of this line so far (two: both ends)
  bool climbing_ = false;           // the line is a climb through a chord's middle, not a row
  bool start_row_ = false;          // the line is the row through where the search began, or a climb from it
  uint32_t climb_lines_ = 0;
  bool detected_ = false;
  bool converged_ = false;          // two lines' chord middles met: the beam is there (detect_q)
  bool last_line_closed_ = false;   // the line before this one found both ends of its chord
  bool link_up_search_ = false;     // the link was up when it began: first where it stays up
  bool unguarded_ = false;          // the link-up region held no beam: the whole radius
  // The guarded row through where a resumed search began (enter()).
  enum class LocalRow : uint8_t { none, pending, running };
  LocalRow local_row_ = LocalRow::none;
  int32_t start_row_cdbm_ = 0;      // the filtered level where the start row began
  bool leg_cut_ = false;            // this leg turned back where the link went down
  int32_t center_mdeg_[2] = {0, 0};
  int32_t radius_mdeg_ = 0;         // half-width of the searched area per axis (the config's, or COMMISSION's)
  int32_t row_ = 0;
  int32_t spacing_mdeg_ = 0;        // row spacing of the pass (0: row 0 not ended yet)
  int32_t pass_ = 0;                // 0: every row; n: the rows halfway between pass n - 1's
  int32_t background_cdbm_ = 0;     // the lowest level the search has seen
  uint32_t start_tick_ = 0;
  int32_t start_q_mdeg_[2] = {0, 0};  // where the mount pointed when the search began
  int32_t start_cdbm_ = 0;            // the filtered level there
  uint32_t search_legs_ = 0;
};

// The search found nothing: parked at the best position found, alarm raised;
// a new acquisition later, backed off.
class ParkedMode final : public SupervisorMode {
 public:
  using SupervisorMode::SupervisorMode;
  AlignMode id() const override { return AlignMode::parked; }
  void update() override;
};

// A fault is active: nothing automatic until the motion layer recovers.
// An alignment the fault interrupted (or a loss left parked) starts again
// once it clears, if the loss remains: no quiet monitor with the beam lost.
class FaultMode final : public SupervisorMode {
 public:
  using SupervisorMode::SupervisorMode;
  AlignMode id() const override { return AlignMode::fault; }
  // interrupted: the supervisor was aligning, or parked, when the fault came.
  void enter(bool interrupted);
  void update() override;

 private:
  bool interrupted_ = false;
  bool entry_level_valid_ = false;
  int32_t entry_level_cdbm_ = 0;  // the filtered level when the fault came
};

// The operator holds (HOLD, ABORT) or moves the mount (GOTO, JOG): nothing
// automatic until START_ALIGN.
class OperatorMode final : public SupervisorMode {
 public:
  OperatorMode(AlignContext& ctx, ModeSwitch& next, AlignMode id) : SupervisorMode(ctx, next), id_(id) {}
  AlignMode id() const override { return id_; }
  void update() override {}

 private:
  AlignMode id_;
};

}  // namespace aa::fw
