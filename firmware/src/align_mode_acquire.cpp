#include <algorithm>

#include "aa/fw/align_modes.hpp"

namespace aa::fw {

void AcquireMode::enter(bool resume) {
  stage_ = Stage::next_row;
  other_end_pending_ = false;
  detected_ = false;
  ctx_.searching = true;
  if (resume) return;  // the rows, the pass, the budget and the best go on
  for (std::size_t a = 0; a < 2; ++a) {
    center_mdeg_[a] = ctx_.has_last_good ? ctx_.last_good.q_mdeg[a] : ctx_.motion.angle_mdeg(static_cast<hal::Axis>(a));
  }
  row_ = 0;
  pass_ = 0;
  search_legs_ = 0;
  // The receiver threshold in the reading's own terms: the reference less the
  // plan's clear-sky margin (an offset of the reading cancels).
  ctx_.link_up_threshold_cdbm = ctx_.rsl.config().expected_rsl_cdbm - ctx_.config.fade_margin_cdb;
  link_up_search_ = ctx_.config.fade_margin_cdb > 0 &&
                    ctx_.rsl.filtered_cdbm() >= ctx_.link_up_threshold_cdbm + AlignContext::kLinkUpGuardCdb;
  ctx_.link_up_tick = ctx_.ticks;
  leg_cut_ = false;
  dead_rows_ = 0;
  ctx_.has_rejected = false;
  start_tick_ = ctx_.ticks;
  start_q_mdeg_[0] = ctx_.motion.angle_mdeg(hal::Axis::q1);
  start_q_mdeg_[1] = ctx_.motion.angle_mdeg(hal::Axis::q2);
  start_cdbm_ = ctx_.rsl.filtered_cdbm();
  ctx_.best_cdbm = -20000;
}

void AcquireMode::park(const char* reason) {
  // A best below the start's level plus its noise and the alarm margin is
  // noise on a floor (or a fade down to it), not a beam: the mount goes back
  // to where it began, not to a noise peak that would leave it off the beam
  // once the fade ends.
  if (ctx_.best_cdbm < start_cdbm_ + ctx_.rsl.config().alarm_margin_cdb + ctx_.noise_of_best_cdb()) {
    ctx_.best_q_mdeg[0] = start_q_mdeg_[0];
    ctx_.best_q_mdeg[1] = start_q_mdeg_[1];
  }
  ctx_.futile_tries = sat_inc(ctx_.futile_tries);
  next_.to_parked(reason);
}

void AcquireMode::on_sample(const AlignSample& s) {
  if (!s.ok) return;
  ctx_.note_best(s.cdbm, s.q_mdeg);
  const int32_t beam = ctx_.config.beamwidth_mdeg;
  const bool near_rejected = ctx_.has_rejected && abs32(s.q_mdeg[0] - ctx_.rejected_q_mdeg[0]) < beam &&
                             abs32(s.q_mdeg[1] - ctx_.rejected_q_mdeg[1]) < beam;
  if (stage_ == Stage::sweeping && !detected_ && !near_rejected &&
      s.cdbm >= ctx_.beam_level_cdbm() - ctx_.config.detect_margin_cdb) {
    detected_ = true;
    ctx_.detect_q_mdeg[0] = s.q_mdeg[0];
    ctx_.detect_q_mdeg[1] = s.q_mdeg[1];
  }
}

int32_t AcquireMode::row_rate_mdeg_s() const {
  // A row must see the main beam: three readings while it crosses one HPBW,
  // so at most f x HPBW / 3 (the fastest useful scan). With the link up, a
  // row's end may lie where it is down: no faster than the axis can brake
  // from within kLinkUpBrakeMs there.
  const int64_t seeing = int64_t{ctx_.config.rsl_update_hz} * ctx_.config.beamwidth_mdeg / 3;
  const int64_t braking = guarded() ? ctx_.motion.rate_to_stop_within_mdeg_s(hal::Axis::q1, kLinkUpBrakeMs) : seeing;
  return static_cast<int32_t>(std::clamp<int64_t>(std::min(seeing, braking), 1, 1000000));
}

void AcquireMode::update() {
  const AlignConfig& c = ctx_.config;
  if (ctx_.ticks - start_tick_ > c.search_budget_s * c.tick_hz) {
    ctx_.motion.stop_motion();
    park("search budget spent: parked at the best position found");
    return;
  }
  // Two passes: first the near field (most slips are a few degrees), then
  // the whole search radius.
  const int32_t radius = pass_ == 0 ? std::min(c.search_near_mdeg, c.search_radius_mdeg) : c.search_radius_mdeg;
  const int32_t low = std::max(center_mdeg_[0] - radius, -c.soft_limit_mdeg);
  const int32_t high = std::min(center_mdeg_[0] + radius, c.soft_limit_mdeg);
  switch (stage_) {
    case Stage::next_row: update_next_row(radius); break;
    case Stage::to_row: update_to_row(low, high); break;
    case Stage::sweeping: update_sweeping(low, high); break;
    case Stage::braking:  // braked: back to where the beam was seen
      if (ctx_.motion.moving()) return;
      ctx_.go(ctx_.detect_q_mdeg[0], ctx_.detect_q_mdeg[1]);
      stage_ = Stage::to_detection;
      break;
    case Stage::to_detection:
      if (ctx_.motion.moving()) return;
      next_.to_peak("main beam found: peaking");
      break;
  }
}

void AcquireMode::update_next_row(int32_t radius_mdeg) {
  // Rows at 0, +h, -h, +2h, ... from the centre.
  const AlignConfig& c = ctx_.config;
  const int32_t ring = (row_ + 1) / 2;
  const int32_t offset = ring * c.search_step_mdeg * (row_ % 2 == 1 ? 1 : -1);
  // Two guarded rows in a row whose start had the link down (a ring on
  // both sides): the region where the link stays up is covered, and the
  // beam is not in it. The whole radius follows, unguarded: finding the
  // beam is worth the outage its crossing costs.
  if (guarded() && dead_rows_ >= 2) {
    pass_ = 1;
    row_ = 0;
    return;
  }
  if (ring * c.search_step_mdeg > radius_mdeg) {
    if (pass_ == 0 && c.search_near_mdeg < c.search_radius_mdeg) {
      pass_ = 1;  // the near field is clear: the whole radius
      row_ = 0;
      return;
    }
    park("search area covered: parked at the best position found");
    return;
  }
  const int32_t el = center_mdeg_[1] + offset;
  ++row_;
  if (el > c.soft_limit_mdeg || el < -c.soft_limit_mdeg) return;  // outside the travel: next row
  // A search that began with the link up changes rows where the level was
  // best (the fast axis goes back first), not out at a row's end where
  // the link is down: the slow row change is where an outage would last.
  ctx_.go(guarded() ? ctx_.best_q_mdeg[0] : ctx_.motion.angle_mdeg(hal::Axis::q1), el);
  settle_ticks_ = 0;
  stage_ = Stage::to_row;
}

void AcquireMode::update_to_row(int32_t low_mdeg, int32_t high_mdeg) {
  // On the row: sweep to its far end (both ends, from the middle).
  MotionPort& motion = ctx_.motion;
  if (motion.moving()) return;
  if (guarded()) {
    // The row change itself took the link down: not a row to sweep.
    if (settle_ticks_++ < ctx_.ms_to_ticks(ctx_.derived.settle_ms)) return;  // the reading catches up first
    if (ctx_.rsl.latest_cdbm() < ctx_.link_up_threshold_cdbm + AlignContext::kLinkUpGuardCdb) {
      ++dead_rows_;
      stage_ = Stage::next_row;
      return;
    }
    dead_rows_ = 0;
  }
  const int32_t az = motion.angle_mdeg(hal::Axis::q1);
  const bool far_is_low = az - low_mdeg > high_mdeg - az;
  ctx_.go(guarded() ? (far_is_low ? high_mdeg : low_mdeg) : (far_is_low ? low_mdeg : high_mdeg),
          motion.angle_mdeg(hal::Axis::q2), row_rate_mdeg_s());
  other_end_pending_ = guarded();
  ++search_legs_;
  stage_ = Stage::sweeping;
}

void AcquireMode::update_sweeping(int32_t low_mdeg, int32_t high_mdeg) {
  // on_sample() flags a detection.
  MotionPort& motion = ctx_.motion;
  if (detected_) {
    motion.stop_motion();
    stage_ = Stage::braking;
  } else if (guarded() && !leg_cut_ && motion.moving() && !motion.settling() &&
             ctx_.link_down_for_ms() > kLinkUpCrossingMs) {
    // The near field of a search that began with the link up crosses a
    // null (narrow: tens of ms at row speed) but turns back from a region
    // where the link stays down.
    motion.stop_motion();
    leg_cut_ = true;
  } else if ((!motion.moving() || motion.settling()) && other_end_pending_) {
    // Reversed as soon as the row's end is reached: no dwell out there.
    other_end_pending_ = false;
    leg_cut_ = false;
    const int32_t az = motion.angle_mdeg(hal::Axis::q1);
    ctx_.go(az - low_mdeg > high_mdeg - az ? low_mdeg : high_mdeg, motion.angle_mdeg(hal::Axis::q2), row_rate_mdeg_s());
    ++search_legs_;
  } else if (!motion.moving()) {
    leg_cut_ = false;
    stage_ = Stage::next_row;
  }
}

}  // namespace aa::fw
