#include <algorithm>

#include "aa/fw/align_modes.hpp"

namespace aa::fw {

void AcquireMode::enter(bool resume) {
  stage_ = Stage::next_row;
  detected_ = false;
  converged_ = false;
  last_line_closed_ = false;
  ctx_.searching = true;
  climbing_ = false;
  climb_lines_ = 0;
  start_row_ = false;
  if (resume) {
    // The rows, the pass, the budget and the best go on. Resumed from a
    // doubted candidate where the link is up: first, guarded, the row
    // through here and its climbs (its chord is the region above this level,
    // centred on the beam): it leaves the link up, and where its climbs meet
    // the candidate again, that is the beam.
    local_row_ = link_up_now() ? LocalRow::pending : LocalRow::none;
    return;
  }
  local_row_ = LocalRow::none;
  ctx_.beam_met_twice = false;
  for (std::size_t a = 0; a < 2; ++a) {
    const int32_t here = ctx_.motion.angle_mdeg(static_cast<hal::Axis>(a));
    center_mdeg_[a] = ctx_.has_bearing ? ctx_.bearing_q_mdeg[a] : ctx_.has_last_good ? ctx_.last_good.q_mdeg[a] : here;
  }
  radius_mdeg_ = ctx_.has_bearing ? ctx_.bearing_radius_mdeg : ctx_.config.search_radius_mdeg;
  row_ = 0;
  pass_ = 0;
  spacing_mdeg_ = 0;
  search_legs_ = 0;
  ctx_.link_up_threshold_cdbm = ctx_.receiver_threshold_cdbm();  // as the search began
  link_up_search_ = link_up_now();
  unguarded_ = false;
  ctx_.link_up_tick = ctx_.ticks;
  leg_cut_ = false;
  ctx_.has_rejected = false;
  start_tick_ = ctx_.ticks;
  start_q_mdeg_[0] = ctx_.motion.angle_mdeg(hal::Axis::q1);
  start_q_mdeg_[1] = ctx_.motion.angle_mdeg(hal::Axis::q2);
  start_cdbm_ = ctx_.rsl.filtered_cdbm();
  start_row_cdbm_ = start_cdbm_;
  background_cdbm_ = std::max(start_cdbm_, ctx_.rsl.config().floor_cdbm);
  ctx_.best_cdbm = -20000;
}

void AcquireMode::park(AlignReason reason) {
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
  if (stage_ == Stage::sweeping) profile_.add(s.q_mdeg[hal::index(line_axis_)], s.cdbm);
  if (stage_ == Stage::sweeping && !detected_ && !(ctx_.has_rejected && near_rejected(s.q_mdeg, ctx_.config.beamwidth_mdeg)) &&
      s.cdbm >= ctx_.beam_level_cdbm() - ctx_.config.detect_margin_cdb) {
    detected_ = true;
    ctx_.detect_q_mdeg[0] = s.q_mdeg[0];
    ctx_.detect_q_mdeg[1] = s.q_mdeg[1];
    // The level rose past the detection level along this leg: the lobe's
    // peak lies ahead (or here), so the peak's first sweep of this axis
    // heads on (a probe's direction from before the search is of a sidelobe).
    ctx_.sweep_direction[hal::index(line_axis_)] = leg_to_high_ ? 1 : -1;
  }
}

bool AcquireMode::near_rejected(const int32_t (&q_mdeg)[2], int32_t within_mdeg) const {
  return abs32(q_mdeg[0] - ctx_.rejected_q_mdeg[0]) < within_mdeg && abs32(q_mdeg[1] - ctx_.rejected_q_mdeg[1]) < within_mdeg;
}

int32_t AcquireMode::edge_cdbm() const {
  // The bins keep their highest reading: over 128 bins of a flat background
  // the highest lies about 2.5 sigma above it, the lowest as far below, so
  // a rise of 5 sigma plus 3 dB (the reading's accuracy between two points
  // of one sweep, and room for the background's own ripple) is the sidelobe
  // envelope, not noise.
  const int32_t rise = kEdgeRiseCdb + 5 * ctx_.reading_sigma_cdb();
  const int32_t background = std::min(background_cdbm_, profile_.lowest_cdbm(background_cdbm_));
  int32_t edge = sat_i32(int64_t{background} + rise);
  // The row through where the search began, and its climbs, take the chord
  // of the ring the mount is on (the rise below its level): a contour round
  // the beam as well, but one its lines leave within a ring or two, not at
  // the far end of the sidelobes (or where the link goes down).
  if (start_row_) edge = std::max(edge, sat_i32(int64_t{start_row_cdbm_} - rise));
  if (!guarded()) return edge;
  return std::max(edge, ctx_.link_up_threshold_cdbm + AlignContext::kLinkUpGuardCdb);
}

int32_t AcquireMode::sidelobe_reach_mdeg() const {
  // A tapered dish's far sidelobes ((1 - r^2) illumination, the common feed
  // taper) lie under the envelope E(r) = -14 dB - 50 log10(r), r = theta /
  // HPBW (|E|^2 ~ 128 / (pi u^5), u = 3.98 r); a real dish's follow F.699's
  // 25 log10, so they reach further than this model says. The envelope rises
  // above the background by the edge's rise where E(r) = -(D - rise), D the
  // reference less the background: r = 10^((D - rise - 14 dB) / 50 dB). In
  // whole dB, 10^(1 / 50) = 1.04713 per dB (Q16: 68624), from r = 1 (the
  // main lobe) up to kMaxReachHpbw.
  const int32_t rise = kEdgeRiseCdb + 5 * ctx_.reading_sigma_cdb();
  const int64_t depth_cdb = int64_t{ctx_.beam_level_cdbm()} - background_cdbm_ - rise - kEnvelopeAtHpbwCdb;
  int64_t reach_q16 = int64_t{1} << 16;
  for (int64_t db = 100; db <= depth_cdb && reach_q16 < (kMaxReachHpbw << 16); db += 100) {
    reach_q16 = reach_q16 * kReachPerDbQ16 >> 16;
  }
  const int64_t reach = std::min(reach_q16, kMaxReachHpbw << 16) * ctx_.config.beamwidth_mdeg >> 16;
  return static_cast<int32_t>(std::min<int64_t>(reach, kMaxReachMdeg));
}

int32_t AcquireMode::line_rate_mdeg_s() const {
  // A row must see the region of the sidelobes: kReadingsPerReach readings
  // while it crosses one reach, f x reach / 8. A climb must see the main
  // beam: three readings while it crosses one HPBW, f x HPBW / 3 (the
  // fastest useful scan). With the link up, a line's end may lie where it is
  // down: no faster than the axis can brake from within kLinkUpBrakeMs there.
  const int64_t f = ctx_.config.rsl_update_hz;
  const int64_t seeing = climbing_ ? f * ctx_.config.beamwidth_mdeg / 3 : f * sidelobe_reach_mdeg() / kReadingsPerReach;
  const int64_t braking = guarded() ? ctx_.motion.rate_to_stop_within_mdeg_s(line_axis_, kLinkUpBrakeMs) : seeing;
  return static_cast<int32_t>(std::clamp<int64_t>(std::min(seeing, braking), 1, 1000000));
}

void AcquireMode::update() {
  const AlignConfig& c = ctx_.config;
  if (ctx_.ticks - start_tick_ > c.search_budget_s * c.tick_hz) {
    ctx_.motion.stop_motion();
    park(AlignReason::search_budget_spent);
    return;
  }
  switch (stage_) {
    case Stage::next_row: update_next_row(); break;
    case Stage::to_line: update_to_line(); break;
    case Stage::sweeping: update_sweeping(); break;
    case Stage::braking:  // braked: back to where the beam was seen
      if (ctx_.motion.moving()) return;
      ctx_.go(ctx_.detect_q_mdeg[0], ctx_.detect_q_mdeg[1]);
      stage_ = Stage::to_detection;
      break;
    case Stage::to_detection:
      if (ctx_.motion.moving()) return;
      if (converged_ && ctx_.has_rejected && near_rejected(ctx_.detect_q_mdeg, ctx_.config.beamwidth_mdeg / 2)) {
        ctx_.beam_met_twice = true;
        next_.to_peak(AlignReason::climbs_met_again);
      } else {
        next_.to_peak(converged_ ? AlignReason::chords_meet : AlignReason::main_beam_found);
      }
      break;
  }
}

bool AcquireMode::link_up_now() const {
  return ctx_.config.fade_margin_cdb > 0 &&
         ctx_.rsl.filtered_cdbm() >= ctx_.link_up_threshold_cdbm + AlignContext::kLinkUpGuardCdb;
}

void AcquireMode::update_next_row() {
  const AlignConfig& c = ctx_.config;
  if (local_row_ == LocalRow::pending) {
    local_row_ = LocalRow::running;
    start_row_cdbm_ = ctx_.rsl.filtered_cdbm();
    begin_row(ctx_.motion.angle_mdeg(hal::Axis::q2), true);
    return;
  }
  local_row_ = LocalRow::none;  // (its climbs over, the beam not met there: the rows go on)
  if (guarded() && row_ > 0) {
    // The row through where the search began, and the climbs from its
    // chord, covered the region where the link stays up: the beam is not
    // in it. The whole radius follows, unguarded: finding the beam is worth
    // the outage its crossing costs.
    unguarded_ = true;
    row_ = 0;
    return;
  }
  if (row_ > 0 && spacing_mdeg_ == 0) {
    // Row 0 has seen the background: rows one and a half reaches apart pass
    // within 0.75 reach of every point, where the region's chord is still
    // 1.3 reaches long (and a pattern whose sidelobes reach two thirds of the
    // model's is still seen). Never closer than the configured step.
    spacing_mdeg_ = std::max(c.search_step_mdeg, sat_i32(int64_t{sidelobe_reach_mdeg()} * 3 / 2));
  }
  // Pass 0: rows at 0, +s, -s, +2s, ... from the centre; pass n: the rows
  // halfway between pass n - 1's, +-s/2^n, +-3 s/2^n, ...
  const int32_t step = row_ == 0 && pass_ == 0 ? 0 : spacing_mdeg_ >> pass_;
  const int32_t ring = pass_ == 0 ? (row_ + 1) / 2 : 2 * (row_ / 2) + 1;
  const int64_t offset = int64_t{ring} * step * (row_ % 2 == (pass_ == 0 ? 1 : 0) ? 1 : -1);
  if ((offset < 0 ? -offset : offset) > radius_mdeg_) {
    // This pass is done: the next one fills in halfway, down to the step.
    if ((spacing_mdeg_ >> (pass_ + 1)) < c.search_step_mdeg) {
      park(AlignReason::search_area_covered);
      return;
    }
    ++pass_;
    row_ = 0;
    return;
  }
  const int32_t el = sat_i32(center_mdeg_[1] + offset);
  ++row_;
  if (el > c.soft_limit_mdeg || el < -c.soft_limit_mdeg) return;  // outside the travel: next row
  begin_row(el, row_ == 1 && pass_ == 0 && !unguarded_);
}

void AcquireMode::begin_row(int32_t el, bool start_row) {
  const AlignConfig& c = ctx_.config;
  const int32_t radius = radius_mdeg_;
  line_axis_ = hal::Axis::q1;
  line_low_mdeg_ = std::max(center_mdeg_[0] - radius, -c.soft_limit_mdeg);
  line_high_mdeg_ = std::min(center_mdeg_[0] + radius, c.soft_limit_mdeg);
  // From the azimuth the mount is at, brought inside the row (a mount
  // outside the radius, as a commissioning one may be, goes to its edge).
  line_at_mdeg_[0] = std::clamp(ctx_.motion.angle_mdeg(hal::Axis::q1), line_low_mdeg_, line_high_mdeg_);
  line_at_mdeg_[1] = el;
  // Unguarded, the far end first (a mount at one end sweeps the row in one
  // leg); with the link up, the near end first (the outage at it is short).
  const int32_t az = line_at_mdeg_[0];
  const bool far_is_low = az - line_low_mdeg_ > line_high_mdeg_ - az;
  leg_to_high_ = guarded() ? far_is_low : !far_is_low;
  climbing_ = false;
  climb_lines_ = 0;
  last_line_closed_ = false;
  start_row_ = start_row;
  ctx_.go(line_at_mdeg_[0], el);
  stage_ = Stage::to_line;
}

void AcquireMode::update_to_line() {
  if (ctx_.motion.moving()) return;
  profile_.begin(line_low_mdeg_, line_high_mdeg_);
  legs_ = 0;
  sweep_leg(leg_to_high_);
}

void AcquireMode::sweep_leg(bool to_high) {
  const std::size_t a = hal::index(line_axis_);
  int32_t target[2] = {line_at_mdeg_[0], line_at_mdeg_[1]};
  target[a] = to_high ? line_high_mdeg_ : line_low_mdeg_;
  // A mount already at the other end sweeps the whole line in this leg.
  const int32_t here = ctx_.motion.angle_mdeg(line_axis_);
  const int32_t tolerance = ctx_.config.beamwidth_mdeg / 2;
  const bool from_other_end = to_high ? here <= line_low_mdeg_ + tolerance : here >= line_high_mdeg_ - tolerance;
  legs_ += from_other_end ? 2 : 1;
  ++search_legs_;
  leg_to_high_ = to_high;
  leg_cut_ = false;
  ctx_.go(target[0], target[1], line_rate_mdeg_s());
  stage_ = Stage::sweeping;
}

void AcquireMode::update_sweeping() {
  // on_sample() flags a detection and fills the profile.
  MotionPort& motion = ctx_.motion;
  if (detected_) {
    motion.stop_motion();
    stage_ = Stage::braking;
    return;
  }
  const LineProfile::Chord chord = profile_.chord(edge_cdbm(), gap_mdeg());
  const bool moving = motion.moving() && !motion.settling();
  // A leg back over the part of the line the last one covered goes on to
  // where no reading was taken: near the floor the link flickers up and down
  // there, and cut in it the leg would never reach the line's other half (a
  // one-sided chord, and its climb off the beam).
  const bool new_ground = !profile_.reached_beyond(motion.angle_mdeg(line_axis_), leg_to_high_ ? 1 : -1);
  if (moving && guarded() && !leg_cut_ && new_ground && ctx_.link_down_for_ms() > kLinkUpCrossingMs) {
    // A search that began with the link up crosses a null (narrow: tens of
    // ms at line speed) but turns back from where the link stays down: the
    // link-down contour is a ring around the beam too, a chord's end.
    motion.stop_motion();
    leg_cut_ = true;
    return;
  }
  if (moving && chord.seen && (leg_to_high_ ? chord.closed_high : chord.closed_low)) {
    motion.stop_motion();  // this leg has found its edge of the chord: no further out
    return;
  }
  if (moving) return;
  const bool both_edges = chord.seen && chord.closed_low && chord.closed_high;
  if (legs_ < 2 && !both_edges) {
    sweep_leg(!leg_to_high_);  // reversed as soon as the end is reached: no dwell out there
    return;
  }
  end_line(chord);
}

int32_t AcquireMode::gap_mdeg() const {
  // The nulls between the rings the chord crosses are narrower than the
  // rings' spacing (about lambda / D = 0.8-1 HPBW): a dip of 1.5 HPBW, or two
  // bins, is the chord's end.
  const int32_t bin = (line_high_mdeg_ - line_low_mdeg_) / LineProfile::kBins;
  return std::max(ctx_.config.beamwidth_mdeg * 3 / 2, 2 * bin);
}

void AcquireMode::end_line(const LineProfile::Chord& chord) {
  background_cdbm_ = std::min(background_cdbm_, profile_.lowest_cdbm(background_cdbm_));
  if (!chord.seen || climb_lines_ >= kMaxClimbLines) {
    stage_ = Stage::next_row;  // nothing here, or the climbs lost it: the rows go on
    return;
  }
  // The chord's middle is this line's closest approach to the beam: the
  // next line crosses there along the other axis, over the reach on either
  // side of this line (with half again for the model's error).
  const AlignConfig& c = ctx_.config;
  const std::size_t a = hal::index(line_axis_);
  const std::size_t b = 1 - a;
  const int32_t fixed = line_at_mdeg_[b];
  const int32_t span = sat_i32(int64_t{sidelobe_reach_mdeg()} * 3 / 2);
  const int32_t radius = radius_mdeg_;
  // A chord one of whose ends the line did not reach (a leg cut where the
  // link went down, in a null, or the line's end) would pull the middle
  // towards the other: then the highest crest stands for the closest approach.
  const bool closed = chord.closed_low && chord.closed_high;
  const int32_t middle = closed ? chord.mid_mdeg() : profile_.highest_mdeg(chord.mid_mdeg());
  // In the guarded row through a doubted peak the guard cuts the slow
  // axis's legs short of a chord's end: a climb from a closed chord's middle
  // runs through the beam, and its crest (the main lobe, the highest point
  // on it) stands for its middle.
  const bool climb_closed = closed || local_row_ == LocalRow::running;
  if (climbing_ && climb_closed && last_line_closed_ && abs32(middle - line_at_mdeg_[a]) < c.beamwidth_mdeg / 2) {
    // This climb began where the line before it ran, and its chord's middle
    // lies there too: both lines' closest approaches are one point, the
    // beam's, though no reading there reached the detection level (a fade
    // deeper than its margin). Peak takes it from there, and the probe after
    // the peak tells a ring from the main beam as after any peak.
    ctx_.detect_q_mdeg[a] = middle;
    ctx_.detect_q_mdeg[b] = fixed;
    converged_ = true;
    ctx_.go(ctx_.detect_q_mdeg[0], ctx_.detect_q_mdeg[1]);
    stage_ = Stage::to_detection;
    return;
  }
  last_line_closed_ = closed;
  line_at_mdeg_[a] = middle;
  line_low_mdeg_ = std::max({fixed - span, center_mdeg_[b] - radius, -c.soft_limit_mdeg});
  line_high_mdeg_ = std::min({fixed + span, center_mdeg_[b] + radius, c.soft_limit_mdeg});
  // First away from the search's centre: the rows nearer it did not see the
  // beam (a row through the centre: up first).
  leg_to_high_ = fixed >= center_mdeg_[b];
  line_axis_ = static_cast<hal::Axis>(b);
  climbing_ = true;
  ++climb_lines_;
  ctx_.go(line_at_mdeg_[0], line_at_mdeg_[1]);  // along the line's own axis: no relay operation
  stage_ = Stage::to_line;
}

}  // namespace aa::fw
