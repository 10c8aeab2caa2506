#pragma once
// The alignment supervisor's vocabulary: the motion layer it acts through, its
// modes, its configuration and the parameters derived from it. Shared by the
// supervisor (alignment.hpp), its context (align_context.hpp) and its mode
// classes (align_modes.hpp).
#include <cstdint>

#include "aa/fw/fixed_point.hpp"
#include "aa/hal/status.hpp"

namespace aa::fw {

// The modes' other_axis() is hal::other_axis (status.hpp), their abs32()
// fixed_point.hpp's.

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

// The supervisor's configuration (AlignmentSupervisor::configure()).
struct AlignConfig {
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
  /** The closest the search's rows come, mdeg (half the beamwidth): the
      rows are spaced by the sidelobes' reach, and halved where a pattern's
      fall faster than the model, down to this. */
  int32_t search_step_mdeg = 940;
  /** Search radius around the last good position, mdeg. */
  int32_t search_radius_mdeg = 32000;
  /** Soft limits the search stays within, mdeg. */
  int32_t soft_limit_mdeg = 44000;
  /** Time budget of one acquisition, s. */
  uint32_t search_budget_s = 900;
  /** After giving up, a new acquisition this much later, s. */
  uint32_t retry_after_s = 1800;
  /** Peak iterations before it settles for the best found. */
  uint32_t max_peak_rounds = 6;
};

// What the configuration and the noise estimate give the modes' timing and
// geometry; each formula is in AlignContext::derive() (align_context.cpp) and
// docs/alignment.md.
struct AlignDerived {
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

// Why verify probes: a slow drop (slope probes: mispointing or a fade?), a
// sudden deep drop or a peak that ended far below the reference (shape
// probes: is the mount on the main beam at all?).
enum class VerifyFor : uint8_t { slow_drop, deep_drop, peak_end };

}  // namespace aa::fw
