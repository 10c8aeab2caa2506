#pragma once
// What the alignment modes share: the motion layer, RSL monitor and NV store
// they act through, the configuration and the parameters derived from it, the
// histories every tick records (angles, levels, the link-up watch), and what one
// alignment hands to the next (the best position, the reference, the cause of
// the alignment, the back-off). Each mode keeps its own sub-states
// (align_modes.hpp); anything two modes read lives here.
#include <array>
#include <cstddef>
#include <cstdint>

#include "aa/fw/align_types.hpp"
#include "aa/fw/fixed_point.hpp"
#include "aa/fw/nv_position.hpp"
#include "aa/fw/rsl_monitor.hpp"
#include "aa/fw/rsl_noise.hpp"
#include "aa/fw/ticks.hpp"

namespace aa::fw {

// One raw reading, paired with the joint angles of when the beam made it.
struct AlignSample {
  bool ok;            // a valid reading (not missed, not railed)
  bool below_range;   // at the detector's floor: a bound, not a level (RslMonitor)
  bool consecutive;   // no reading was lost before it
  int32_t cdbm;
  int32_t q_mdeg[2];  // the angles one RSL lag ago
};

// The filtered level every kEveryTicks ticks, the last kLevels of them: how the
// level got where it is (the slow step rule and the settle check look back).
class LevelHistory {
 public:
  static constexpr uint32_t kEveryTicks = 10;
  static constexpr std::size_t kLevels = 64;  // 6.4 s at 100 Hz: the step rule looks back 4.5 s

  void configure(uint32_t tick_hz) { tick_hz_ = tick_hz; }
  void record(uint32_t tick, int32_t filtered_cdbm);
  bool full() const { return count_ == kLevels; }
  // The level about ms ago (the oldest kept, if further back).
  int32_t ago(uint32_t ms) const;
  // The mean of kMeanLevels levels centred on centre_ms ago.
  static constexpr uint32_t kMeanLevels = 5;   // 0.5 s
  static constexpr uint32_t kMeanHalfMs = 200;  // from a mean's centre to its ends
  int32_t mean_around(uint32_t centre_ms) const;
  uint32_t every_ms() const { return kEveryTicks * 1000 / tick_hz_; }

 private:
  uint32_t tick_hz_ = 100;
  std::array<int32_t, kLevels> levels_{};
  std::size_t next_ = 0;
  std::size_t count_ = 0;
};

// A dwell: wait for a move to end (or to settle into its window), then for the
// reading to settle, then average readings.
class Dwell {
 public:
  void after_move() { start(Phase::moving); }
  void here() { start(Phase::settling); }  // no move: the mean where the mount is
  // One tick; true (average_cdbm set) once `samples` readings are averaged.
  bool update(const MotionPort& motion, RslMonitor& rsl, uint32_t settle_ticks, uint32_t samples, int32_t& average_cdbm);
  // The finished mean took a reading below the detector's range: it is a
  // bound, no level to compare (RslMonitor, "Below range").
  bool bounded() const { return bounded_; }

 private:
  enum class Phase : uint8_t { moving, settling, averaging, done };
  void start(Phase phase) {
    phase_ = phase;
    ticks_ = 0;
  }
  Phase phase_ = Phase::done;
  uint32_t ticks_ = 0;
  bool bounded_ = false;
};

class AlignContext {
 public:
  AlignContext(MotionPort& motion_port, RslMonitor& rsl_monitor, NvPosition& nv_store)
      : motion(motion_port), rsl(rsl_monitor), nv(nv_store) {}

  // Takes a configuration check_config() accepted.
  void configure(const AlignConfig& c);
  // Every tick, before the mode's: counters and histories.
  void tick();
  // A reading popped from the monitor: the noise estimate and the reading's
  // sequence, and the angles of when the beam made it.
  AlignSample sample(const RslReading& reading);

  // Derived parameters, with the noise as estimated now (docs/alignment.md).
  AlignDerived derive() const;
  // The noise the averages must beat: the online estimate, floored.
  int32_t reading_sigma_cdb() const;
  // How far the best of many raw readings of a flat level lies above it:
  // about sigma sqrt(2 ln n), 4.3 sigma for 10^4 readings; 5 sigma with room.
  // A best reading counts as a better level only beyond this.
  int32_t noise_of_best_cdb() const { return 5 * reading_sigma_cdb(); }
  // The level the main beam gives in the present conditions: the reference,
  // or lower, the fade level, though never below the receiver threshold (the
  // reference less the plan's clear-sky margin: the link was up then). What
  // a search detects and a peak accepts as the main beam is judged on it;
  // the reference itself is only ever set from a clear-sky peak.
  int32_t beam_level_cdbm() const;
  // Near the peak the loss is 12 (theta / HPBW)^2 dB: k in cdB/deg^2.
  int32_t curvature_cdb_per_deg2() const;
  // At the alignment task's rate (ticks.hpp: rounded up, saturated).
  uint32_t ms_to_ticks(uint32_t ms) const { return fw::ms_to_ticks(ms, config.tick_hz); }
  // A loss this end cannot fix is looked at again after base_s, backed off.
  uint32_t backed_off_ticks(uint32_t base_s) const;

  // Motion, clamped to the soft limits; the return of the motion layer's
  // move_to() (false: refused).
  bool go(int32_t q1_mdeg, int32_t q2_mdeg, int32_t rate_mdeg_s = 0);
  bool go_axis(hal::Axis axis, int32_t q_mdeg, int32_t rate_mdeg_s = 0);  // the other axis stays

  void note_best(int32_t cdbm, const int32_t (&q_mdeg)[2]);
  void save_last_good();
  // How long the raw reading has been below the link-up threshold, ms.
  uint32_t link_down_for_ms() const;
  // The receiver threshold in the reading's terms: the reference less the
  // plan's clear-sky margin (an offset of the reading cancels); the link
  // counts as up kLinkUpGuardCdb above it (the reading's accuracy).
  int32_t receiver_threshold_cdbm() const { return sat_sub(rsl.config().expected_rsl_cdbm, config.fade_margin_cdb); }
  int32_t link_up_cdbm() const { return sat_add(receiver_threshold_cdbm(), kLinkUpGuardCdb); }
  static constexpr int32_t kLinkUpGuardCdb = 300;  // "up": 3 dB above the threshold (the reading's accuracy)
  static constexpr int32_t kSettledFallCdb = 50;   // a level falling less than 0.5 dB in 2 s has settled
  // How far two filtered levels of a steady link may differ: 3 rms of their
  // difference, 3 sqrt 2 sigma / sqrt(window readings), and kSettledFallCdb
  // at least. A noisy reading's filtered level moves by more than 0.5 dB on
  // noise alone (1.5 dB over 4 readings: 0.75 dB rms, 3.2 dB band).
  int32_t level_band_cdb() const;
  // Whether every filtered level of the last span_ms was made with the mount
  // still: it stood still that long, plus the filtered level's lag behind
  // the beam (the reading's lag and the filter's span). A probe's dips in a
  // look-back window read as a trend or a settling that is not there.
  bool still_levels_over(uint32_t span_ms) const;
  // A fall faster than any fade over W (fast_fall_window_ms()), before_cdbm
  // the level W earlier and fall_cdb how far it fell: onto the detector's
  // floor, a slip the step detectors cannot measure (the floor is a bound,
  // they restart on it); anywhere, a slip whatever the step rules make of it
  // in noise, or one mid-probe.
  bool fell_faster_than_fades(int32_t& before_cdbm, int32_t& fall_cdb) const;
  uint32_t fast_fall_window_ms() const;
  // How far the filtered level trails the readings: its window of
  // window_samples update periods, ms (rsl_update_hz >= 1: check_config()).
  uint32_t filter_span_ms() const { return rsl.config().window_samples * 1000u / config.rsl_update_hz; }

  // Angle history, one entry per tick, for pairing lagged readings with angles.
  // Sized for the slowest reading served at 100 Hz: lag = AGC tau + half an
  // update period = 2 s + 0.5 s (1 Hz) < 256 ticks = 2.56 s. Kept as each
  // tick's step, int16 mdeg (1 KB of RAM for both axes), with the newest
  // angle and the angle at the reading's lag, which each tick moves on by
  // the step entering the lag: the same angles as a history of int32 mdeg.
  // A step beyond the int16 range (32.767 deg in one tick: no mount moves
  // that fast; the encoders' first reading can jump that far from the
  // history's start at 0) restarts the axis's history at the new angle.
  static constexpr std::size_t kHistory = 256;

  MotionPort& motion;
  RslMonitor& rsl;
  NvPosition& nv;
  AlignConfig config{};
  AlignDerived derived{};
  RslNoise noise;
  LevelHistory levels;

  uint32_t ticks = 0;              // since configure()
  uint32_t mode_ticks = 0;         // since the mode was entered (saturates)
  uint32_t near_expected_tick = 0;  // last tick with the filtered RSL within 1 dB of the reference
  // Since the mount last moved (saturates); from the start, every level is
  // of a still mount.
  uint32_t still_ticks = UINT32_MAX;

  // The reference: the plan seeds it, a level measured on the peak replaces it.
  int32_t plan_cdbm = 0;           // the link plan's RSL, from the RSL monitor at configure()
  bool reference_measured = false;

  // The alignment under way: what started it.
  bool sudden_start = false;        // a sudden drop
  // ... deeper than the main lobe's skirt (in_lobe_drop): the beam may have
  // left. A shallower one leaves the mount on the main lobe (the first
  // sidelobe lies 17.6 dB down even on a uniform dish), so what the level
  // does afterwards is the weather's.
  bool sudden_deep = false;
  // A probe the level spoiled saw it fall past the skirt: maybe a slip, maybe
  // a fast fade. A clean shape probe tells; a reading below range does not.
  bool fell_deep_mid_probe = false;
  bool started_far_below = false;   // or just after a start, far below the reference
  // The monitor saw the level fall, with the mount still, faster than any
  // fade and deeper than the main lobe's skirt (fell_faster_than_fades()'s
  // rule anywhere), though the step rules called nothing: a slip in noise, or
  // a rain cell arriving as a step. Kept while the alarm stands.
  bool fell_fast_deep = false;
  int32_t trigger_level_cdbm = 0;   // the filtered level when it began
  // A sudden drop in a fade the supervisor had judged one (on its peak, below
  // the reference): the level just before the drop. A slip does not change
  // the weather, so this is what the main beam gives now.
  bool has_fade_level = false;
  int32_t fade_level_cdbm = 0;
  bool shape_rechecked = false;     // a peak that ended far below was probed once already
  // A shape probe the level's own change spoiled: probed again, with the same
  // trigger, once the level settles (the drop that started it stays news,
  // even in a fade judged before it).
  bool relook_pending = false;
  VerifyFor relook_for = VerifyFor::deep_drop;
  // Probes in a row that the level's own change spoiled, and how long the
  // monitor waits before the next re-look (VerifyMode::relook_after_level_moved()).
  uint32_t spoiled_probes = 0;
  uint32_t relook_wait_ticks = 0;
  bool searching = false;           // an acquisition is under way (peak may hand back to it)
  // Whether a search can find what a probe here did not: the beam may have
  // left (a sudden deep drop, a start far below, a search under way). Else
  // a flat or unreadable probe is a fade: no blind search.
  bool beam_may_have_left() const { return sudden_deep || started_far_below || searching; }

  // What the alignments found, and what they make of a loss they cannot fix.
  bool fade = false;
  bool beyond_mount = false;
  uint32_t futile_tries = 0;        // alignments in a row that ended in the same loss (or parked)
  uint32_t alignments = 0;
  int32_t best_cdbm = -20000;       // best reading since the peak or search began
  int32_t best_q_mdeg[2] = {0, 0};
  StoredPosition last_good{};
  bool has_last_good = false;
  // COMMISSION's bearing: the searches' centre and half-width until a last
  // good position is stored (which then centres them).
  bool has_bearing = false;
  int32_t bearing_q_mdeg[2] = {0, 0};
  int32_t bearing_radius_mdeg = 0;
  int32_t sweep_direction[2] = {1, 1};  // where the next peak sweep of each axis heads

  // The search's memory, across hand-overs to peak and back.
  int32_t detect_q_mdeg[2] = {0, 0};    // where the search saw the beam
  bool has_rejected = false;            // a candidate peak turned out not to be the main beam
  int32_t rejected_q_mdeg[2] = {0, 0};
  // The climbs' chords met again within HPBW / 2 of the rejected candidate:
  // the rings' centre is there, so the beam is, whatever its level or a shape
  // probe spoilt by sway says (a fade under wind). The peak that follows ends
  // the alignment; no second probe, no further search.
  bool beam_met_twice = false;
  int32_t link_up_threshold_cdbm = 0;   // the receiver threshold in the reading's terms
  uint32_t link_up_tick = 0;            // last tick the raw reading was above it (plus the guard)

 private:
  static constexpr uint32_t kMaxBackoffDoublings = 6;
  // This tick's angles into the history.
  void record_angles();
  // The history of one axis restarted at angle_mdeg: every entry of it.
  void restart_history(std::size_t axis, int32_t angle_mdeg);

  std::array<int16_t, kHistory> angle_steps_[2] = {};  // entry - the entry before, mdeg
  int32_t newest_mdeg_[2] = {0, 0};                    // the newest entry
  int32_t lagged_mdeg_[2] = {0, 0};                    // the entry lagged_ticks_ before the newest
  std::size_t lagged_ticks_ = 0;
  std::size_t history_next_ = 0;
  uint32_t last_seq_ = 0;
};

}  // namespace aa::fw
