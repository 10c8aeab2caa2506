#pragma once
// The alignment supervisor: watches the RSL and, when it drops because the
// mount moved, finds the far end again with nothing but the RSL reading and
// its own encoders, then stops. Runs at a fixed rate (Config::tick_hz).
//
// Modes (each transition is published as an align_event_t):
//   monitor  watching; a step (StepDetector, or the RSL monitor's alarm with
//            a trend-corrected step) or a sustained drop below the measured
//            reference starts an alignment: a sudden drop of up to
//            in_lobe_drop goes straight to peak, a deeper one to verify's
//            shape probe, a slow one (rain, drift) to verify's slope probe.
//   verify   probes where the mount points, with motion derived from the beam
//            and the reading (Derived). After a slow drop, slope probes of
//            +-HPBW/15 per axis: mispointing has a slope, a fade has none.
//            After a sudden deep drop (a slip, a rain step or the far end), a restart far below the
//            reference, or a peak that ended far below it, shape probes at
//            0, +-d, +-2d: the main beam drops k d^2 and four times that, a
//            floor or a ripple does not. Fade: back to monitor, flagged, not
//            chasing it; never a search before the shape says "not here".
//   peak     per axis (the connected one first, so the relay switches once):
//            one sweep sampled while moving (at least 12 readings), a fit of
//            the main beam's known curvature (PeakFit), a move to the fitted
//            peak. Repeated while the RSL still improves. A peak that ends far
//            below the reference goes to verify's shape probe (a fade on the
//            peak, or a sidelobe: acquire).
//   acquire  raster search around the last good position: rows along the
//            fast horizontal axis, half a beamwidth apart, no faster than the
//            reading can see the beam, in order of their distance; a search
//            that began with the link up keeps its near field where the link
//            stays up. Any reading near the reference stops it and hands over
//            to peak. Bounded by the soft limits and a time budget.
//   parked   the search found nothing: parked at the best position found,
//            alarm raised; a new acquisition after retry_after_s, backed off
//            (x2 each time the same loss remains).
//   hold     the operator froze automatic alignment (HOLD or ABORT).
//   manual   the operator moved the mount (GOTO, JOG): no automatic action
//            until START_ALIGN.
//   fault    a fault is active (docs/faults.md): nothing automatic until it clears.
#include <array>
#include <cstdint>

#include "aa/fw/config_error.hpp"
#include "aa/fw/fixed_point.hpp"
#include "aa/fw/nv_position.hpp"
#include "aa/fw/peak_fit.hpp"
#include "aa/fw/rsl_monitor.hpp"
#include "aa/fw/rsl_noise.hpp"
#include "aa/fw/step_detector.hpp"
#include "aa/hal/status.hpp"

namespace aa::fw {

// What the supervisor may ask of the motion layer (the firmware implements it).
class MotionPort {
 public:
  // Moves both joints to target (one at a time, relay switched at most once),
  // no faster than max_rate_mdeg_s (0: as fast as the axis goes); false if a
  // target is beyond the soft limits or the relay is in fault.
  virtual bool move_to(const int32_t (&target_mdeg)[2], int32_t max_rate_mdeg_s) = 0;
  virtual void stop_motion() = 0;
  virtual bool moving() const = 0;
  // On the last leg, with the reference at the target: the axis is settling
  // into its in-position window. A new target on the same axis may follow at
  // once; the relay still waits until the axis is in position.
  virtual bool settling() const = 0;
  virtual int32_t angle_mdeg(hal::Axis axis) const = 0;
  virtual hal::Axis connected_axis() const = 0;
  // The highest rate from which the axis stops within time_ms (its model
  // braking at full drive), mdeg/s.
  virtual int32_t rate_to_stop_within_mdeg_s(hal::Axis axis, uint32_t time_ms) const = 0;
  virtual bool fault() const = 0;

 protected:
  // Never deleted through this interface: no virtual destructor, so no
  // deleting destructor that would pull operator delete into the image.
  ~MotionPort() = default;
};

// The values are align_status_t's MODE_* (static_assert in firmware.cpp).
enum class AlignMode : int8_t { monitor = 0, verify = 1, peak = 2, acquire = 3, hold = 4, manual = 5, fault = 6, parked = 7 };
inline constexpr int8_t kAlignModeCount = 8;

// The one table of mode names, for telemetry decoders, logs and benches; a
// number outside the modes (a corrupt record) is "?".
const char* align_mode_name(int8_t mode);
inline const char* align_mode_name(AlignMode mode) { return align_mode_name(static_cast<int8_t>(mode)); }

class AlignmentSupervisor {
 public:
  struct Config {
    /** Rate of update() calls, Hz (100: every RSL reading). */
    uint32_t tick_hz = 100;
    /** Half-power beamwidth of our antenna, mdeg (0.3 m at 38.5 GHz: 1888). */
    int32_t beamwidth_mdeg = 1888;
    /** Delay of the RSL reading behind the beam (AGC lag + update), ms. */
    uint32_t rsl_lag_ms = 60;
    /** The reading: new values per second, Hz (1 .. 1000); AGC detector time
        constant, ms; data-sheet noise, cdB rms (the prior of the online
        estimate); resolution, cdB. Every dwell, average, probe size and sweep
        speed is derived from these and the beamwidth (see derive()). */
    uint32_t rsl_update_hz = 100;
    uint32_t agc_tau_ms = 50;
    int32_t noise_cdb = 30;
    int32_t resolution_cdb = 10;
    /** A drop by the alarm margin within this time is a slip (rain builds slower), ms. */
    uint32_t sudden_drop_ms = 500;
    /** The fastest fade the path can produce, cdB/s (ITU-R P.1623: a few dB/s
        in convective cells; 5 dB/s bounds the envelope). The step detector
        calls no step whose fall this rate explains. */
    int32_t max_fade_rate_cdb_per_s = 500;
    /** Commissioning: the first level measured on our own peak becomes the
        reference if it is within this of the plan (the reading's offset, up
        to +-5 dB, and the plan's own error); further below it is a fade. cdB. */
    int32_t plan_tolerance_cdb = 600;
    /** The link plan's clear-sky margin, cdB: the planned RSL less the
        receiver threshold (BER 1e-6). With the measured reference it places the
        threshold in the reading's own terms; 0: unknown (no outage guard). */
    int32_t fade_margin_cdb = 0;
    /** While a drop is judged a fade, it is probed again this often, s. */
    uint32_t fade_recheck_s = 300;
    /** Deepest drop peak still starts from; deeper: acquire, cdB. */
    int32_t in_lobe_drop_cdb = 1500;
    /** Peak sweep width, mdeg (0.6 beamwidth). */
    int32_t peak_sweep_mdeg = 1100;
    /** A fitted peak more than this below expected is not the main beam, cdB. */
    int32_t accept_margin_cdb = 800;
    /** During the search, a reading within this of expected stops it: main beam, cdB. */
    int32_t detect_margin_cdb = 1200;
    /** Search row spacing, mdeg (half the beamwidth). */
    int32_t search_step_mdeg = 940;
    /** Search radius around the last good position, mdeg. */
    int32_t search_radius_mdeg = 32000;
    /** The first pass searches only this near field, mdeg. */
    int32_t search_near_mdeg = 6000;
    /** Soft limits the search stays within, mdeg. */
    int32_t soft_limit_mdeg = 44000;
    /** Time budget of one acquisition, s. */
    uint32_t search_budget_s = 900;
    /** After giving up, a new acquisition this much later, s. */
    uint32_t retry_after_s = 1800;
    /** Peak iterations before it settles for the best found. */
    uint32_t max_peak_rounds = 6;
  };

  // What configure() and the noise estimate give the supervisor's timing and
  // geometry; each formula is in derive() (alignment.cpp) and docs/alignment.md.
  struct Derived {
    uint32_t settle_ms;              // a dwell after a move: 3 AGC time constants + one update
    int32_t slope_probe_mdeg;        // verify's slope probe: HPBW / 15 (0.05 dB of loss)
    uint32_t slope_probe_samples;    // readings averaged per slope-probe position
    int32_t slope_needed_cdb_per_deg;  // a slope this steep is mispointing worth peaking
    int32_t shape_probe_mdeg;        // the shape probe: the offset where the main beam loses shape_drop
    int32_t shape_drop_cdb;          // its expected drop on the main beam's peak
    uint32_t shape_probe_samples;    // readings averaged per shape-probe position
    uint32_t level_samples;          // readings averaged to judge a peak round (0.1 dB)
    int32_t sweep_rate_mdeg_s;       // peak sweeps: enough readings per beamwidth for the fit
  };

  struct Status {
    AlignMode mode;
    bool fade;
    bool beyond_mount;         // on our own peak after a sudden drop: the loss lies beyond this mount
    bool reference_measured;   // the reference is a level measured on the peak (else the plan)
    int32_t best_cdbm;
    int32_t best_q_mdeg[2];
    int32_t last_good_q_mdeg[2];
    bool has_last_good;
    uint32_t alignments;
    uint32_t search_legs;
  };

  // An event, for the firmware to publish: from, to, a static reason string.
  struct Event {
    AlignMode from;
    AlignMode to;
    const char* reason;
  };

  AlignmentSupervisor(MotionPort& motion, RslMonitor& rsl, NvPosition& nv) : motion_(motion), rsl_(rsl), nv_(nv) {}

  hal::Status configure(const Config& config);
  // The rule config breaks first (field, reason, value, bound), or none.
  static ConfigError check_config(const Config& config);
  // The beams served: 0.2 .. 20 deg (a 1.8 m dish at 86 GHz is 0.14 deg: below).
  static constexpr int32_t kMinBeamwidthMdeg = 200;
  static constexpr int32_t kMaxBeamwidthMdeg = 20000;

  // One tick, after the RSL monitor's update(). Returns true and fills event
  // when the mode changed.
  bool update(Event& event);

  // Operator commands.
  void start_align();   // from any mode but fault: align now
  void hold();          // freeze: no automatic alignment
  void abort();         // stop motion and hold
  // The operator's reference (SET_EXPECTED_RSL): it stands as if measured.
  hal::Status set_reference(int32_t reference_cdbm);
  void manual();        // the operator moves the mount

  Status status() const;
  AlignMode mode() const { return mode_; }
  // The parameters derived from the configuration and the noise estimated now.
  const Derived& derived() const { return derived_; }
  int32_t noise_cdb() const { return noise_.rms_cdb(); }

 private:
  enum class Step : uint8_t { moving, settling, averaging, done };

  // Why verify probes: a slow drop (slope probes: mispointing or a fade?), a
  // sudden deep drop or a peak that ended far below the reference (shape
  // probes: is the mount on the main beam at all?).
  enum class VerifyFor : uint8_t { slow_drop, deep_drop, peak_end };
  enum class ProbeStage : uint8_t { start, centre, plus, minus, plus_again, minus_far, plus_far, back, judge };
  // What a shape probe found on one axis.
  enum class Shape : uint8_t { on_peak, mispointed, not_main_beam, level_moved };
  enum class AcquireStage : uint8_t { next_row, to_row, sweeping, braking, to_detection };

  void enter(AlignMode mode, const char* reason);
  void update_monitor();
  void begin_verify(VerifyFor why, const char* reason);
  void update_verify();
  void update_slope_probe();
  void update_shape_probe();
  Shape judge_shape() const;
  bool near_drop_rules_out_main_beam() const;
  void ratchet_reference();
  Derived derive() const;
  void update_peak();
  void update_acquire();
  void update_parked();
  void begin_peak();
  void begin_acquire(bool resume = false);
  void begin_sweep(hal::Axis axis, int32_t from_mdeg, int32_t to_mdeg);
  // How the filtered RSL went since the sweep began: still undecided, fallen
  // from the start without rising (the peak is behind), or risen and fallen
  // again (past the peak).
  enum class SweepTrend : uint8_t { undecided, downhill, past_peak };
  SweepTrend sweep_trend();
  void add_to_fit(int32_t x_mdeg, int32_t cdbm);
  static constexpr int32_t kFitDepthCdb = 1000;      // the known-curvature parabola holds this far below the peak
  int32_t offset_for_drop_mdeg(int32_t drop_cdb) const;
  static constexpr int32_t kNothingToGainCdb = 50;   // a drop this small: within 0.2 beamwidth of the peak (0.39 deg)
  static constexpr int32_t kSweepMarginMdeg = 300;   // a first sweep reaches this far past the offset the drop implies
  static constexpr int64_t kSweepReadings = 12;    // a sweep's fit needs 8 readings in its span: 12 over the sweep
  static constexpr int32_t kMinSweepMdeg = 450;      // enough span for the fit (a third of it) above the noise
  static constexpr uint32_t kMaxAxisSweeps = 3;      // per axis and round, while the peak lies beyond reach
  static constexpr int32_t kRiseCdb = 30;            // a sweep that rose this much found the uphill side
  static constexpr int32_t kFallCdb = 150;           // filtered fall (5 x its noise) that ends or turns a sweep
  bool go(int32_t q1_mdeg, int32_t q2_mdeg, int32_t rate_mdeg_s = 0);
  void go_axis(int32_t q_mdeg, int32_t rate_mdeg_s = 0);  // axis_ to q, the other stays
  void record_angles();
  int32_t lagged_angle(hal::Axis axis) const;
  void collect_samples(bool into_fit);
  bool probe_step(int32_t& average_cdbm, uint32_t samples);
  void finish_alignment(const char* reason);
  // The mount is on its own peak with the level measured there: a new
  // reference (commissioning, or the link back at it), or a loss that lies
  // beyond this mount (a fade; after a sudden drop, the far end).
  // probed: a probe showed the mount on its peak (only then may commissioning
  // take a level below the plan).
  void conclude_on_peak(int32_t level_cdbm, bool probed, const char* at_reference, const char* fade,
                        const char* beyond_reason);
  void record_level(int32_t filtered_cdbm);
  int32_t level_ago(uint32_t ms) const;
  static constexpr uint32_t kMeanLevels = 5;     // levels in a mean: 0.5 s
  static constexpr uint32_t kMeanHalfMs = 200;   // from a mean's centre to its ends
  static constexpr int64_t kTrendDeadbandCdb = 20;  // a trend under 0.2 dB/s is none
  int32_t level_mean_around(uint32_t centre_ms) const;
  uint32_t level_every_ms() const { return kLevelEveryTicks * 1000 / config_.tick_hz; }
  bool step_detected() const;
  // The fast path: the StepDetector called a step on the raw readings and the
  // filtered level is the alarm margin below the level before it fell.
  bool fast_step_detected() const;
  // The noise the averages must beat: the online estimate, floored (derive()).
  int32_t reading_sigma_cdb() const;
  void save_last_good();
  static constexpr uint32_t kCommissionS = 10;  // at plan this long with nothing stored: store it
  static constexpr int32_t kSettledFallCdb = 50;  // a level falling less than 0.5 dB in 2 s has settled
  void note_best(int32_t cdbm, int32_t q1_mdeg, int32_t q2_mdeg);
  uint32_t ms_to_ticks(uint32_t ms) const { return (ms * config_.tick_hz + 999u) / 1000u; }
  int32_t curvature_cdb_per_deg2() const;

  MotionPort& motion_;
  RslMonitor& rsl_;
  NvPosition& nv_;
  Config config_{};
  bool configured_ = false;

  AlignMode mode_ = AlignMode::monitor;
  const char* pending_reason_ = nullptr;
  AlignMode pending_from_ = AlignMode::monitor;
  uint32_t ticks_ = 0;           // since configure()
  uint32_t mode_ticks_ = 0;      // since the mode was entered
  uint32_t near_expected_tick_ = 0;  // last tick with filtered RSL within 1 dB of expected
  // Filtered RSL every kLevelEveryTicks, the last kLevels of them: how the level got where it is.
  static constexpr uint32_t kLevelEveryTicks = 10;
  static constexpr std::size_t kLevels = 64;  // 6.4 s: the step detector looks back 4.5 s (hold 2 s + sudden_drop 0.5 s + 2 s)
  std::array<int32_t, kLevels> levels_{};
  std::size_t level_next_ = 0;
  std::size_t level_count_ = 0;
  bool fade_ = false;
  bool beyond_mount_ = false;
  bool sudden_start_ = false;        // the alignment began with a sudden drop
  bool started_far_below_ = false;   // or just after a start, far below the reference
  int32_t trigger_level_cdbm_ = 0;   // the filtered level when it began
  uint32_t futile_tries_ = 0;        // alignments in a row that ended in the same loss (or parked)
  static constexpr uint32_t kMaxBackoffDoublings = 6;
  uint32_t backed_off_ticks(uint32_t base_s) const;
  bool reference_measured_ = false;
  int32_t plan_cdbm_ = 0;            // the link plan's RSL, from the RSL monitor at configure()

  // Angle history, one entry per tick, for pairing lagged readings with angles.
  // Sized for the slowest reading served at 100 Hz: lag = AGC tau + half an
  // update period = 2 s + 0.5 s (1 Hz) < 256 ticks = 2.56 s; 2 KB of RAM.
  static constexpr std::size_t kHistory = 256;
  std::array<int32_t, kHistory> angle_history_[2] = {};
  std::size_t history_next_ = 0;

  RslNoise noise_;
  // Fed every raw reading in monitor with the mount still; restarted on any
  // other mode, a move or a missed or railed reading.
  StepDetector step_detector_;
  uint32_t last_seq_ = 0;
  Derived derived_{};
  VerifyFor verify_for_ = VerifyFor::slow_drop;
  ProbeStage probe_stage_ = ProbeStage::start;
  bool second_pass_ = false;                    // verify is probing its second axis
  int32_t probe_levels_cdbm_[6] = {};  // shape probe, in order: 0, +d, -d, +2d, -2d, 0
  bool probe_cut_short_ = false;       // the +-d pair already ruled out the main beam
  bool shape_rechecked_ = false;                // peak_end: one more peak after a mispointed verdict
  // The reference follows the level up: a link steadily above it (the plan was
  // low, or the rain that lowered the measured reference has gone).
  uint32_t above_reference_ticks_ = 0;       // into the current 5 s window
  int64_t above_reference_sum_cdbm_ = 0;     // of the filtered level over it (|.| < 2^31 x 11000)
  uint32_t above_reference_first_sample_ = 0;  // the monitor's sample count when it began

  // A probe or sweep in progress.
  Step step_ = Step::done;
  uint32_t step_ticks_ = 0;
  int stage_ = 0;                 // position within the current mode's sequence
  int32_t probe_plus_cdbm_ = 0;
  int32_t probe_minus_cdbm_ = 0;
  int32_t sweep_center_mdeg_ = 0;
  int32_t sweep_width_mdeg_ = 0;
  int32_t slope_cdb_per_deg_[2] = {0, 0};  // verify's probe slopes
  int32_t sweep_direction_[2] = {1, 1};    // where the next peak sweep of each axis heads
  bool second_axis_ = false;               // this peak round has done its first axis
  bool peak_beyond_[2] = {false, false};   // the last fit of the axis lay beyond the sweep's reach
  uint32_t axis_sweeps_ = 0;               // sweeps of axis_ since the round turned to it
  bool may_reverse_ = false;               // this sweep may still turn if it heads downhill
  uint32_t sweep_ticks_ = 0;               // since the sweep began
  int32_t sweep_start_cdbm_ = 0;           // filtered RSL when the sweep began (once the filter caught up)
  int32_t sweep_max_cdbm_ = 0;             // highest filtered RSL since
  int32_t sweep_best_cdbm_ = 0;            // best reading of the sweep
  int32_t sweep_best_x_mdeg_ = 0;          // where it was, from the origin
  int32_t fit_lowest_cdbm_ = 0;            // lowest reading in the fit
  hal::Axis axis_ = hal::Axis::q1;
  int32_t origin_mdeg_ = 0;
  PeakFit fit_;
  uint32_t peak_round_ = 0;
  int32_t round_start_cdbm_ = 0;
  int32_t fitted_peak_cdbm_ = 0;

  // Search.
  AcquireStage acquire_stage_ = AcquireStage::next_row;
  bool link_up_search_ = false;     // the link was up when it began: rows change where the level was best
  bool other_end_pending_ = false;  // this row still sweeps its other half
  bool leg_cut_ = false;            // this leg turned back where the link would go down
  int32_t link_up_threshold_cdbm_ = 0;  // the receiver threshold in the reading's terms
  uint32_t link_up_tick_ = 0;           // last tick the raw reading was above it (plus the guard)
  static constexpr uint32_t kLinkUpCrossingMs = 100;  // a null is crossed in less at row speed; a dead region is not
  uint32_t link_down_for_ms() const;
  uint32_t dead_rows_ = 0;              // consecutive guarded rows that never saw the link up
  static constexpr int32_t kLinkUpGuardCdb = 300;  // "up": 3 dB above the threshold (the reading's accuracy)
  static constexpr uint32_t kLinkUpBrakeMs = 300;  // a row's end costs at most this much outage to brake
  int32_t row_rate_mdeg_s() const;
  // The near field of a search that began with the link up keeps it up; the
  // whole radius after it (the beam was not within reach) runs unguarded.
  bool guarded() const { return link_up_search_ && search_pass_ == 0; }
  int32_t center_mdeg_[2] = {0, 0};
  int32_t row_ = 0;
  int search_pass_ = 0;          // 0: the near field, 1: the whole radius
  uint32_t acquire_start_tick_ = 0;
  uint32_t search_legs_ = 0;
  bool detected_ = false;
  bool searching_ = false;        // an acquisition is under way (peak may hand back to it)
  bool has_rejected_ = false;     // a candidate peak turned out not to be the main beam
  int32_t rejected_q_mdeg_[2] = {0, 0};
  int32_t detect_q_mdeg_[2] = {0, 0};

  int32_t best_cdbm_ = -20000;
  int32_t best_q_mdeg_[2] = {0, 0};
  StoredPosition last_good_{};
  bool has_last_good_ = false;
  uint32_t alignments_ = 0;
};

}  // namespace aa::fw
