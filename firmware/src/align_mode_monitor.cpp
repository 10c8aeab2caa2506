#include <algorithm>

#include "aa/fw/align_modes.hpp"
#include "aa/fw/isqrt.hpp"

namespace aa::fw {

bool MonitorMode::configure() {
  StepDetector::Config step{};
  step.update_hz = ctx_.config.rsl_update_hz;
  step.agc_tau_ms = ctx_.config.agc_tau_ms;
  step.min_drop_cdb = ctx_.rsl.config().alarm_margin_cdb;
  step.max_fade_rate_cdb_per_s = std::clamp<int32_t>(ctx_.config.max_fade_rate_cdb_per_s, 1, 100000);
  step.noise_cdb = ctx_.reading_sigma_cdb();
  return step_detector_.configure(step);
}

void MonitorMode::enter() {
  ctx_.shape_rechecked = false;
  ctx_.beam_met_twice = false;
  // Its history is of the mount still in monitor; its thresholds follow the
  // noise as estimated now (an estimate updated on every reading would count
  // the step it is to call as noise).
  step_detector_.restart();
  step_detector_.set_noise(ctx_.reading_sigma_cdb());
  below_reference_windows_ = 0;
}

void MonitorMode::on_sample(const AlignSample& sample) {
  if (!sample.ok || sample.below_range) {
    step_detector_.restart();
    return;
  }
  step_detector_.add(sample.cdbm, sample.consecutive && !ctx_.motion.moving());
}

void MonitorMode::update() {
  RslMonitor& rsl = ctx_.rsl;
  if (!rsl.valid()) return;
  const int32_t filtered = rsl.filtered_cdbm();
  // A link at plan for a while with nothing stored (first start): this is the
  // commissioned position, the centre of any later search.
  if (!ctx_.has_last_good && !ctx_.motion.moving() && ctx_.ticks - ctx_.near_expected_tick == 0 &&
      ctx_.mode_ticks >= ctx_.config.tick_hz * kCommissionS) {
    ctx_.save_last_good();
  }
  // A step the fast path called starts the alignment without the alarm's hold.
  int32_t before_cdbm = filtered;  // the level before the step, if one was called
  // Down in the band where the detector's floor reads, the floor bends every
  // fall into a "step": only a fall faster than any fade is one there. (The
  // re-look below waits until the level is out of it.)
  const bool at_floor = filtered <= RslMonitor::floor_band_top_cdbm(rsl.config());
  // The floor's rule anywhere (fell_faster_than_fades(): over W, a fall by more
  // than any fade covers, R W, plus the alarm margin, which is 2.8 rms of
  // two filtered levels' difference: the filter's length keeps each level's
  // rms within margin / 4), the mount still over W and the history full
  // (its first levels are no readings), deeper than the main lobe's skirt
  // (in_lobe_drop): no fade's ramp, whatever the step rules make of it in
  // noise. Kept until the level is back where the alarm clears (it is not
  // raised yet while the fall is judged: the alarm's hold).
  // Such a fall is a step off the floor too, once the filter has taken it in
  // (the filtered level fell past the skirt and settled: fall_settled()):
  // the step rules' windows assume a level settled 0.4 s after the slip, and
  // behind a noisy reading's long filter they may call nothing, leaving a
  // 45 dB step at once to be judged a slow drop.
  if (filtered > rsl.clear_cdbm()) ctx_.fell_fast_deep = false;
  int32_t fell_from_cdbm = filtered;
  int32_t fall_cdb = 0;
  const bool fell_fast = ctx_.fell_faster_than_fades(fell_from_cdbm, fall_cdb);
  const bool fell_fast_deep = fell_fast && ctx_.levels.full() && ctx_.still_levels_over(ctx_.fast_fall_window_ms()) &&
                              fall_cdb > ctx_.config.in_lobe_drop_cdb;
  if (fell_fast_deep) ctx_.fell_fast_deep = true;
  if (at_floor && fell_fast) before_cdbm = fell_from_cdbm;
  bool fast = at_floor ? fell_fast : fast_step_detected(before_cdbm);
  if (!fast && fell_fast_deep && fell_from_cdbm - filtered > ctx_.config.in_lobe_drop_cdb && fall_settled()) {
    before_cdbm = fell_from_cdbm;
    fast = true;
  }
  const bool sudden = (!at_floor && step_detected(before_cdbm)) || fast;
  bool touch_up = false;
  ratchet_reference(touch_up);
  if (!rsl.alarm()) {
    ctx_.beyond_mount = false;
    ctx_.futile_tries = 0;  // the link is back: the next drop is news
    ctx_.spoiled_probes = 0;
  }
  if (ctx_.relook_pending && !sudden) {
    if (!rsl.alarm()) {
      ctx_.relook_pending = false;  // the level came back: nothing to look at
    } else {
      // The re-look stands for any other trigger until the level settles,
      // and after probes spoiled in a row, backed off (relook_after_level_moved()).
      // In the floor's band the level does not settle into a probe's use
      // (relook_at_floor()).
      if (ctx_.motion.moving() || ctx_.mode_ticks < ctx_.relook_wait_ticks) return;
      const AlignReason why = at_floor ? relook_at_floor() : level_settled() ? AlignReason::level_settled : AlignReason::none;
      if (why == AlignReason::none) return;
      ctx_.relook_pending = false;
      ++ctx_.alignments;
      next_.to_verify(ctx_.relook_for, why);
      return;
    }
  }
  if (ctx_.fade) {
    if (!rsl.alarm()) ctx_.fade = false;  // the level is back: the fade is over
    // During a fade only a sudden further drop, or the periodic re-check
    // (a slow drift hides as a fade), is looked at again.
    const bool recheck = ctx_.mode_ticks >= ctx_.backed_off_ticks(ctx_.config.fade_recheck_s);
    if (!fast && !(rsl.alarm() && (sudden || recheck))) return;
  } else if (!rsl.alarm() && !fast) {
    if (!touch_up) return;
    ++ctx_.alignments;
    note_trigger(false, false, filtered);
    next_.to_verify(VerifyFor::slow_drop, AlignReason::small_loss_stays);
    return;
  }
  // Far below the reference just after a start (a power loss mid-move), or
  // after a sudden deep drop: the beam may be lost, or a deep fade came.
  // Only the beam's shape where the mount points tells; no search before it.
  const bool just_started = !ctx_.levels.full();
  const bool deep = rsl.drop_cdb() > ctx_.config.in_lobe_drop_cdb;
  note_trigger(sudden, just_started && deep, before_cdbm);
  if (deep && (just_started || sudden)) {
    ++ctx_.alignments;
    next_.to_verify(VerifyFor::deep_drop, just_started ? AlignReason::started_far_below
                                                       : AlignReason::sudden_deep_drop);
    return;
  }
  // A level still falling (rain building) would make the probe's readings
  // differ in time as well as in angle: wait until it settles.
  if (!sudden && level_falling()) return;
  ++ctx_.alignments;
  if (!sudden) {
    next_.to_verify(VerifyFor::slow_drop, AlignReason::slow_sustained_drop);
  } else {
    next_.to_peak(AlignReason::sudden_drop_peaking);
  }
}

bool MonitorMode::level_falling() const {
  if (!ctx_.still_levels_over(2000)) return true;  // not known to have stopped
  return ctx_.levels.ago(2000) - ctx_.rsl.filtered_cdbm() > ctx_.level_band_cdb();
}

bool MonitorMode::level_settled() const {
  // Within the band over 2 s and over 4 s: a noisy reading's band is wide
  // (3 dB at 1.5 dB rms), and a fade still falling at half of it per second
  // leaves it over the longer span.
  if (!ctx_.still_levels_over(4000)) return false;
  const int32_t now = ctx_.rsl.filtered_cdbm();
  const int32_t band = ctx_.level_band_cdb();
  return abs32(ctx_.levels.ago(2000) - now) <= band && abs32(ctx_.levels.ago(4000) - now) <= band;
}

AlignReason MonitorMode::relook_at_floor() const {
  // A slow drop's verdict "below the reading's range" (conclude_below_range(),
  // no probe spoiled) waits for the reading: a fade there is never searched;
  // so does a probe the level spoiled by a fall a fade can make (rain building
  // through the probe onto the floor: a search would leave the mount off
  // the beam when it eases). A probe that saw the level fall faster than any
  // fade (note_slip_during_probe()), or that a sudden deep drop started (a
  // start far below, a search under way: beam_may_have_left()), is the
  // monitor's sudden fall to the floor (fell_faster_than_fades()) seen mid-probe:
  // the beam may have left, and waiting for the reading to leave the floor
  // leaves a slip off the beam for good. The far end off the air reads there
  // just as a slip does, for a radio's restart, kFarEndRestartS (about a
  // minute): after that, the shape is probed (below range there: searched).
  if (ctx_.spoiled_probes == 0 || !ctx_.beam_may_have_left()) return AlignReason::none;
  if (uint64_t{ctx_.mode_ticks} < uint64_t{kFarEndRestartS} * ctx_.config.tick_hz) return AlignReason::none;
  return AlignReason::relook_at_floor_fell_fast;
}

void MonitorMode::note_trigger(bool sudden, bool far_below, int32_t before_cdbm) {
  ctx_.relook_pending = false;  // a new trigger replaces a spoiled probe's
  ctx_.spoiled_probes = 0;
  ctx_.fell_deep_mid_probe = false;
  ctx_.sudden_start = sudden;
  ctx_.sudden_deep = sudden && before_cdbm - ctx_.rsl.filtered_cdbm() > ctx_.config.in_lobe_drop_cdb;  // the step's own fall
  ctx_.started_far_below = far_below;
  ctx_.trigger_level_cdbm = ctx_.rsl.filtered_cdbm();
  ctx_.has_fade_level = sudden && ctx_.fade;
  ctx_.fade_level_cdbm = before_cdbm;
}

void MonitorMode::ratchet_reference(bool& touch_up_due) {
  // Mispointing only ever lowers the level: a link steadily above the
  // reference means the reference is low (a plan below the real link, a
  // reading with a positive offset, a peak measured in rain). Over windows of
  // 5 s with the mount still, the mean level against the reference: above it
  // by 3 rms of that mean (sigma / sqrt(readings), at least 0.5 dB), the mean
  // becomes the reference.
  RslMonitor& rsl = ctx_.rsl;
  if (ctx_.motion.moving() || rsl.alarm()) {
    above_reference_ticks_ = 0;
    below_reference_windows_ = 0;
    return;
  }
  if (above_reference_ticks_ == 0) {
    above_reference_sum_cdbm_ = 0;
    above_reference_first_sample_ = rsl.sample_count();
  }
  above_reference_sum_cdbm_ += rsl.filtered_cdbm();
  if (++above_reference_ticks_ < 5 * ctx_.config.tick_hz) return;
  const int64_t mean = above_reference_sum_cdbm_ / above_reference_ticks_;
  const int64_t readings = std::max<int64_t>(1, rsl.sample_count() - above_reference_first_sample_);
  const int64_t three_rms =
      3 * ctx_.noise.rms_cdb() / static_cast<int64_t>(std::max<uint64_t>(isqrt(static_cast<uint64_t>(readings)), 1));
  const int64_t margin = std::max<int64_t>(50, three_rms);
  above_reference_ticks_ = 0;
  // The touch-up: under the reference by its margin and by 3 rms of the mean.
  const int64_t touch_up_margin = std::max<int64_t>(kTouchUpCdb, three_rms);
  if (mean < rsl.config().expected_rsl_cdbm - touch_up_margin) {
    if (++below_reference_windows_ >= kTouchUpWindows) {
      below_reference_windows_ = 0;
      touch_up_due = true;
    }
  } else {
    below_reference_windows_ = 0;
  }
  if (mean > rsl.config().expected_rsl_cdbm + margin && rsl.set_expected(static_cast<int32_t>(mean)) == hal::Status::ok) {
    ctx_.reference_measured = true;
  } else if (mean >= rsl.config().expected_rsl_cdbm - margin) {
    ctx_.reference_measured = true;  // the link sits at the reference: it is confirmed
  }
}

bool MonitorMode::fast_step_detected(int32_t& before_cdbm) const {
  const StepDetector::Verdict& v = step_detector_.verdict();
  if (!v.step) return false;
  // The filtered level before the fall: a level period older than the fall
  // (the filter trails it). Now it must be the alarm margin below that, and
  // have come down to the step's level within half the margin: a deep drop
  // is judged deep (probed before any search) on the level it fell to.
  const int32_t before = ctx_.levels.ago(v.ago_ms + ctx_.levels.every_ms());
  const int32_t margin = ctx_.rsl.config().alarm_margin_cdb;
  if (ctx_.rsl.filtered_cdbm() > before - std::max(margin, v.drop_cdb - margin / 2)) return false;
  before_cdbm = before;
  return true;
}

bool MonitorMode::fall_settled() const {
  // The filter and the AGC have taken the whole fall in: the level then (3
  // AGC tau, the filter's span and a level period ago) within the alarm
  // margin of now. The trigger's level is then the one the fall ended at.
  const uint32_t settle_ms = 3 * ctx_.config.agc_tau_ms + ctx_.filter_span_ms() + ctx_.levels.every_ms();
  return ctx_.levels.ago(settle_ms) - ctx_.rsl.filtered_cdbm() <= ctx_.rsl.config().alarm_margin_cdb;
}

bool MonitorMode::step_detected(int32_t& before_cdbm) const {
  // A slip: the level fell by the margin within sudden_drop_ms, more than its
  // trend before (rain building) explains, and has stayed on that trend for
  // the alarm's hold time. The end of a rain ramp is a bend, not a step, and
  // an accelerating fade falls faster after than before.
  const LevelHistory& levels = ctx_.levels;
  const uint32_t hold_ms = ctx_.rsl.config().hold_ms;
  const uint32_t sudden_ms = ctx_.config.sudden_drop_ms;
  if (!levels.full() || hold_ms < 1000) return false;
  // Each level is a mean over 0.5 s: a trend from two single filtered levels
  // is noisy enough (0.1 dB/s at 0.3 dB rms) to hide a 2 dB slip once
  // extrapolated. The windows by their centres, in ms ago: the slip came at
  // least hold_ms and at most hold_ms + sudden_drop_ms ago.
  const uint32_t half_ms = LevelHistory::kMeanHalfMs;
  const uint32_t now_ms = half_ms;
  const uint32_t after_ms = hold_ms - 400 - half_ms;  // from 0.4 s after the latest possible slip: settled
  const uint32_t before_ms = hold_ms + sudden_ms + half_ms + 100;  // ends before the earliest
  const uint32_t earlier_ms = before_ms + 1000;
  const int64_t earlier = levels.mean_around(earlier_ms);
  const int64_t before = levels.mean_around(before_ms);
  const int64_t after = levels.mean_around(after_ms);
  const int64_t now = levels.mean_around(now_ms);
  const int64_t span_before_ms = earlier_ms - before_ms;  // the trend
  const int64_t span_step_ms = before_ms - after_ms;      // the step
  const int64_t span_after_ms = after_ms - now_ms;        // it stayed
  const int64_t margin = ctx_.rsl.config().alarm_margin_cdb;
  // The fall per span_before_ms, 1 s (> 0: falling); within the noise of two
  // means (3 sigma: 0.2 dB) it counts as none, so extrapolating it adds no noise.
  const int64_t raw_trend = earlier - before;
  int64_t trend = raw_trend < kTrendDeadbandCdb && raw_trend > -kTrendDeadbandCdb ? 0 : raw_trend;
  // Levels of a probe's dips lie low: an older dip reads as a rise before
  // the step, and a step against a rise is inflated. A look-back not all of
  // a still mount may show a fall, never a rise.
  if (trend < 0 && !ctx_.still_levels_over(earlier_ms + half_ms)) trend = 0;
  const int64_t step = (before - after) - trend * span_step_ms / span_before_ms;
  const int64_t stayed = (after - now) - trend * span_after_ms / span_before_ms;
  // After a slip the level falls as fast as before it; rain building up falls
  // faster and faster. So the rates must agree, to a third of the margin (3
  // sigma of the means' noise) and an eighth of the trend.
  const int64_t slack = margin / 3 + (trend < 0 ? -trend : trend) / 8;
  // And the fall came within sudden_drop_ms, as a slip's does: the largest
  // fall over that time, about when the slip can have been, less the trend's
  // share. Rain at 2 dB/s piles up a "step" between the means; it never falls
  // the margin faster than its own trend within half a second.
  int64_t sudden_fall = 0;
  for (uint32_t newer_ms = after_ms + half_ms; newer_ms + sudden_ms <= before_ms; newer_ms += levels.every_ms()) {
    sudden_fall = std::max<int64_t>(sudden_fall, int64_t{levels.ago(newer_ms + sudden_ms)} - levels.ago(newer_ms));
  }
  sudden_fall -= trend * sudden_ms / span_before_ms;
  if (step < margin || sudden_fall < margin || stayed > slack || stayed < -slack || before - now < margin) return false;
  before_cdbm = static_cast<int32_t>(before);
  return true;
}

}  // namespace aa::fw
