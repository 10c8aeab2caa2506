#include <algorithm>
#include <cstddef>

#include "aa/fw/align_modes.hpp"
#include "aa/fw/isqrt.hpp"

namespace aa::fw {

void PeakMode::enter() {
  stage_ = Stage::to_sweep_start;
  round_ = 0;
  second_axis_ = false;
  axis_sweeps_ = 0;
  peak_beyond_[0] = peak_beyond_[1] = false;
  swept_ = false;
  axis_ = ctx_.motion.connected_axis();
  round_start_cdbm_ = ctx_.rsl.filtered_cdbm();
  fitted_peak_cdbm_ = -20000;
  ctx_.best_cdbm = -20000;
}

void PeakMode::on_sample(const AlignSample& sample) {
  if (!sample.ok) return;
  ctx_.note_best(sample.cdbm, sample.q_mdeg);
  if (stage_ == Stage::sweeping) sweep_.add(sample.q_mdeg[hal::index(axis_)] - origin_mdeg_, sample.cdbm);
}

int32_t PeakMode::offset_for_drop_mdeg(int32_t drop_cdb) const {
  // Near the beam drop = k theta^2: theta = 1000 sqrt(drop / k) mdeg.
  if (drop_cdb <= 0) return 0;
  const uint64_t theta2_mdeg2 =
      static_cast<uint64_t>(drop_cdb) * 1000000u / static_cast<uint64_t>(ctx_.curvature_cdb_per_deg2());
  return static_cast<int32_t>(isqrt(theta2_mdeg2));
}

void PeakMode::update() {
  switch (stage_) {
    case Stage::to_sweep_start: update_sweep_start(); break;
    case Stage::at_sweep_start: {
      if (ctx_.motion.moving() && !ctx_.motion.settling()) return;
      const int32_t width = sweep_width_mdeg_;
      const std::size_t a = hal::index(axis_);
      origin_mdeg_ = ctx_.motion.angle_mdeg(axis_);
      const int32_t to_mdeg = sweep_center_mdeg_ + ctx_.sweep_direction[a] * width / 2;
      sweep_.begin(ctx_.curvature_cdb_per_deg2());
      ctx_.go_axis(axis_, to_mdeg,
                   Sweep::rate_mdeg_s(to_mdeg - origin_mdeg_, ctx_.config.rsl_update_hz, ctx_.derived.sweep_rate_mdeg_s));
      // A first sweep heads where the last one went: a sudden drop tells no direction.
      may_reverse_ = round_ == 0 && axis_sweeps_ == 0;
      ++axis_sweeps_;
      swept_ = true;
      stage_ = Stage::sweeping;
      break;
    }
    case Stage::sweeping: update_sweeping(); break;
    case Stage::at_axis_peak: update_at_axis_peak(); break;
    case Stage::judge_round: judge_round(); break;
    case Stage::back_to_best:
      if (ctx_.motion.moving()) return;
      stage_ = Stage::to_sweep_start;
      break;
  }
}

void PeakMode::update_sweep_start() {
  const std::size_t a = hal::index(axis_);
  sweep_center_mdeg_ = ctx_.motion.angle_mdeg(axis_);
  refining_ = round_ != 0 && !peak_beyond_[a];
  if (!refining_) {
    // First round, or the peak lay beyond the last sweep's reach: sweep on
    // from where the axis is, at once, no further than the drop allows the
    // peak to be; the known curvature places it even behind the start.
    const int32_t drop = ctx_.beam_level_cdbm() - ctx_.rsl.filtered_cdbm();
    if (round_ == 0 && !peak_beyond_[a] && drop < kNothingToGainCdb) {
      stage_ = Stage::at_axis_peak;  // this axis is on the beam already: a sweep would only take it off
      return;
    }
    sweep_width_mdeg_ = std::clamp(offset_for_drop_mdeg(drop) + kSweepMarginMdeg, kMinSweepMdeg, ctx_.config.peak_sweep_mdeg);
    sweep_center_mdeg_ += ctx_.sweep_direction[a] * sweep_width_mdeg_ / 2;
    stage_ = Stage::at_sweep_start;
    return;
  }
  // Later rounds refine with a quarter of the sweep, centred, so they
  // never take a nearly aligned beam far off again.
  sweep_width_mdeg_ = ctx_.config.peak_sweep_mdeg / 4;
  ctx_.go_axis(axis_, sweep_center_mdeg_ - ctx_.sweep_direction[a] * sweep_width_mdeg_ / 2);
  stage_ = Stage::at_sweep_start;
}

void PeakMode::update_sweeping() {
  // Fit; go to the peak, but no further than half a sweep beyond it.
  const int32_t width = sweep_width_mdeg_;
  const std::size_t a = hal::index(axis_);
  MotionPort& motion = ctx_.motion;
  if (motion.moving() && !motion.settling()) {
    // The filtered level trails the beam by the sensor lag and the filter
    // (window_samples readings: that many update periods).
    const uint32_t filter_ticks = ctx_.rsl.config().window_samples * ctx_.config.tick_hz / ctx_.config.rsl_update_hz;
    const Sweep::Trend trend = sweep_.trend(ctx_.rsl.filtered_cdbm(), ctx_.ms_to_ticks(ctx_.config.rsl_lag_ms) + filter_ticks);
    if (trend == Sweep::Trend::downhill && may_reverse_) {
      // Falling from the start without ever rising: the peak is behind.
      // The sweep turns and covers the other side from the start.
      motion.stop_motion();
      may_reverse_ = false;
      ctx_.sweep_direction[a] = -ctx_.sweep_direction[a];
      sweep_center_mdeg_ = origin_mdeg_ + ctx_.sweep_direction[a] * width / 2;
      stage_ = Stage::at_sweep_start;
    } else if (trend != Sweep::Trend::undecided) {
      motion.stop_motion();  // past the peak: the rest of the sweep would only go downhill
    }
    return;
  }
  const PeakEstimate e = sweep_.estimate(width / 3);
  // Without a fit, to the best reading; on, if that was where the sweep ended.
  int32_t target = origin_mdeg_ + sweep_.best_x_mdeg();
  peak_beyond_[a] = abs32(target - motion.angle_mdeg(axis_)) < width / 8;
  if (e.valid) {
    const int32_t reach = width;  // from the centre: the sweep's half width plus as much again
    const int32_t fitted = origin_mdeg_ + e.peak_mdeg;
    target = std::clamp(fitted, sweep_center_mdeg_ - reach, sweep_center_mdeg_ + reach);
    peak_beyond_[a] = target != fitted;
    // Within reach, but too few readings over a refine's short span for this
    // noise to tell the peak from where the last round left the axis: it
    // stays there. (Beyond reach, a wider sweep looks again.)
    if (refining_ && !peak_beyond_[a] && !fit_is_significant(e, fitted - sweep_center_mdeg_)) {
      target = sweep_center_mdeg_;
    }
    fitted_peak_cdbm_ = std::max(fitted_peak_cdbm_, e.peak_cdbm);
    // The next sweep of this axis heads towards the side the peak was found on.
    ctx_.sweep_direction[a] = target >= motion.angle_mdeg(axis_) ? 1 : -1;
  }
  ctx_.go_axis(axis_, target);
  stage_ = Stage::at_axis_peak;
}

bool PeakMode::fit_is_significant(const PeakEstimate& e, int32_t offset_mdeg) const {
  // The known-curvature fit's slope 2 k x* has the variance sigma^2 / S
  // (S = sum (x - mean x)^2 of the readings), so x* has the standard error
  // se = sigma / (2 k sqrt S) [deg, S in deg^2], = sigma 10^6 / (2 k sqrt S)
  // in mdeg with S in mdeg^2. Over a refine's quarter of peak_sweep with a
  // dozen readings that is 1.2 deg for a 1.25 dB reading on a 3.8 deg beam,
  // 0.08 deg for a 0.2 dB one on a 1.5 deg beam. An offset within 2 se of
  // the centre is the noise's, not the beam's.
  const int64_t sigma = ctx_.reading_sigma_cdb();
  const int64_t root_spread = static_cast<int64_t>(isqrt(static_cast<uint64_t>(std::max<int64_t>(e.spread_mdeg2, 1))));
  const int64_t k = std::max<int32_t>(ctx_.curvature_cdb_per_deg2(), 1);
  const int64_t se_mdeg = sigma * 1000000 / (2 * k * root_spread);
  return int64_t{abs32(offset_mdeg)} >= 2 * se_mdeg;
}

void PeakMode::update_at_axis_peak() {
  if (ctx_.motion.moving()) return;
  if (peak_beyond_[hal::index(axis_)] && axis_sweeps_ < kMaxAxisSweeps) {
    // The peak lies beyond this sweep's reach: on along this axis
    // before the relay switches; the other axis cannot help it.
    stage_ = Stage::to_sweep_start;
    return;
  }
  axis_sweeps_ = 0;
  if (!second_axis_) {
    second_axis_ = true;
    axis_ = other_axis(axis_);
    stage_ = Stage::to_sweep_start;
    return;
  }
  second_axis_ = false;
  dwell_.here();
  stage_ = Stage::judge_round;
}

void PeakMode::judge_round() {
  int32_t average = 0;
  if (!dwell_.update(ctx_.motion, ctx_.rsl, ctx_.ms_to_ticks(ctx_.derived.settle_ms), ctx_.derived.level_samples, average)) {
    return;
  }
  const RslMonitor::Config& rc = ctx_.rsl.config();
  const int32_t expected = rc.expected_rsl_cdbm;
  const int32_t beam_level = ctx_.beam_level_cdbm();
  const bool improved = average > round_start_cdbm_ + 30;
  const bool main_beam = average >= beam_level - ctx_.config.accept_margin_cdb;
  // Within 0.3 dB of the fitted peak (or of plan): nothing left to gain.
  // The fitted peak counts only when both fits bracketed their peak.
  const bool bracketed = !peak_beyond_[0] && !peak_beyond_[1] && round_ >= 1;
  const bool at_peak = average >= beam_level - 30 || (bracketed && average >= fitted_peak_cdbm_ - 30);
  ++round_;
  const bool last_round = round_ >= ctx_.config.max_peak_rounds;
  const bool worse = average < round_start_cdbm_ - Sweep::kRiseCdb;
  // The best reading is one reading: only beyond its noise is it a better level.
  const int32_t best_level_cdbm = ctx_.best_cdbm - std::max(ctx_.noise_of_best_cdb(), Sweep::kFallCdb);
  if (worse && !last_round && best_level_cdbm > average + Sweep::kRiseCdb) {
    // The round lost level (noise led a fit astray): back to where the best
    // reading was, and peak again from there. A peak never ends below its start.
    ctx_.go(ctx_.best_q_mdeg[0], ctx_.best_q_mdeg[1]);
    round_start_cdbm_ = best_level_cdbm;
    axis_ = ctx_.motion.connected_axis();
    second_axis_ = false;
    stage_ = Stage::back_to_best;
    return;
  }
  if (main_beam && (!improved || at_peak || last_round)) {
    if (average >= expected - rc.alarm_margin_cdb) {
      // Back at the reference, or a real gain: the reference is what the
      // peak measures (the plan only seeds it), so an offset or slope
      // error of the reading hides nothing. But a measured reference is
      // lowered only on evidence that the mean is the beam's peak: swept
      // fits that bracketed it and agree with the mean within 0.3 dB, and a
      // mean beyond 2 rms (0.3 dB: derive()'s level_samples make it good to
      // 0.15 dB) below the reference. A round that skipped its sweeps judged
      // one dwell, maybe in a gust; a round that stopped short of its fitted
      // peak measured a mispointing. Either, repeated, would walk the
      // reference down by up to the alarm margin each time, and the monitor
      // would take the loss for the level (the probe still measures it:
      // verify's "both sides alike").
      const bool peak_level = swept_ && bracketed && average >= fitted_peak_cdbm_ - kLevelNoiseCdb;
      const bool keep = ctx_.reference_measured && average < expected &&
                        (!peak_level || average >= expected - kLevelNoiseCdb);
      if (!keep && ctx_.rsl.set_expected(average) == hal::Status::ok) ctx_.reference_measured = true;
      finish_alignment(AlignReason::aligned_main_beam);
    } else {
      conclude_on_peak(average, false, AlignReason::aligned_main_beam, AlignReason::peak_below_reference_fade,
                       AlignReason::peak_below_reference_beyond);
    }
  } else if ((last_round || (!improved && !main_beam)) && ctx_.beam_met_twice) {
    // Far below the reference on the beam two searches met on: a fade.
    conclude_on_peak(average, false, AlignReason::aligned_main_beam, AlignReason::met_twice_far_below_fade,
                     AlignReason::met_twice_far_below_beyond);
  } else if ((last_round || (!improved && !main_beam)) && !ctx_.shape_rechecked) {
    // Far below the reference: a fade on the peak, or not the main beam.
    // Only the beam's shape tells; a search happens only if it is not there.
    ctx_.has_rejected = true;
    ctx_.rejected_q_mdeg[0] = ctx_.detect_q_mdeg[0];
    ctx_.rejected_q_mdeg[1] = ctx_.detect_q_mdeg[1];
    next_.to_verify(VerifyFor::peak_end, AlignReason::peak_far_below_probing);
  } else if ((last_round || (!improved && !main_beam)) && ctx_.beam_may_have_left()) {
    // Probed once already, peaked again, and still nothing: a sidelobe.
    ctx_.shape_rechecked = false;
    next_.to_acquire(ctx_.searching, AlignReason::peak_far_below_sidelobe);
  } else if (last_round || (!improved && !main_beam)) {
    // The same, but no drop could have taken the mount off the main lobe:
    // it is on its peak in a fade.
    ctx_.shape_rechecked = false;
    conclude_on_peak(average, false, AlignReason::aligned_main_beam, AlignReason::peak_far_below_fade,
                     AlignReason::peak_far_below_beyond);
  } else {
    round_start_cdbm_ = average;
    axis_ = ctx_.motion.connected_axis();
    second_axis_ = false;
    stage_ = Stage::to_sweep_start;
  }
}

}  // namespace aa::fw
