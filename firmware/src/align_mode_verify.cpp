#include <algorithm>
#include <cstddef>

#include "aa/fw/align_modes.hpp"
#include "aa/fw/isqrt.hpp"

namespace aa::fw {

void VerifyMode::enter(VerifyFor why) {
  why_ = why;
  stage_ = Stage::start;
  second_pass_ = false;
  // Nothing of an earlier probe counts: its slopes were of another pointing.
  slope_cdb_per_deg_[0] = slope_cdb_per_deg_[1] = 0;
  inner_only_ = false;
  bounded_ = false;
  fell_suddenly_ = false;
  has_last_dwell_ = false;
  inner_judged_ = false;
  cross_checked_ = false;
  cut_ = Cut::none;
  down_ticks_ = 0;
}

bool VerifyMode::side_took_link_down(int32_t centre_cdbm, Cut cut, int32_t sign) {
  // Do no harm: the link up at the centre, a dwell away from it whose raw
  // readings have shown the link down for longer than a null takes to cross
  // (kLinkDownCutMs, as the search's guard) ends at once. What it cost is
  // the reading's lag and one update period, not the dwell (seconds to
  // minutes at a slow, noisy reading), and what it tells is judged
  // (judge_cut()): the drop there exceeded the margin the centre had.
  // A candidate of a search under way is probed as before: the search has
  // its own guard, and the probe decides whether to search on. The link is
  // up at the centre with the guard above the threshold (as the search has
  // it); a side reads it down below the threshold itself.
  if (ctx_.config.fade_margin_cdb <= 0 || centre_cdbm < ctx_.link_up_cdbm() || ctx_.searching) return false;
  down_ticks_ = ctx_.rsl.latest_cdbm() < ctx_.receiver_threshold_cdbm() ? sat_inc(down_ticks_) : 0;
  if (uint64_t{down_ticks_} * 1000 <= uint64_t{kLinkDownCutMs} * ctx_.config.tick_hz) return false;
  cut_ = cut;
  cut_sign_ = sign;
  // A move just begun would go on otherwise: the motion layer drops a new
  // target within its window of where the axis is, however far the old one.
  ctx_.motion.stop_motion();
  return true;
}

int32_t VerifyMode::cut_drop_shown_cdb(int32_t centre_cdbm) const {
  // The readings that showed the link down lay below the threshold; one raw
  // reading's noise (3 sigma) may have put them there, so the side's level
  // lay at least (centre - threshold - 3 sigma) below the centre.
  return sat_i32(int64_t{centre_cdbm} - ctx_.receiver_threshold_cdbm() - 3 * int64_t{ctx_.reading_sigma_cdb()});
}

void VerifyMode::conclude_link_at_risk() {
  // The margin left is within what the main beam drops beside the mount: no
  // probe here tells the beam without taking the link down, and a blind
  // search would take it down for longer. It stays where it is, up; no
  // position is stored (not known to be the beam); looked at again as a
  // loss this end cannot fix, backed off (the fade's re-check).
  const uint32_t tries = ctx_.futile_tries;
  ctx_.searching = false;
  ctx_.relook_pending = false;
  ctx_.fade = true;
  ctx_.beyond_mount = false;
  ctx_.futile_tries = sat_inc(tries);
  next_.to_monitor(AlignReason::probe_link_at_risk);
}

void VerifyMode::note_dwell(int32_t average_cdbm) {
  // A slip while the mount probes: the monitor's step rules see only a still
  // mount, so the probe itself watches. From an earlier dwell's mean to this
  // one's, dt later, the fastest fade falls R dt and the probe's own
  // positions (within 2d of the origin: 4 k d^2 beyond the centre's) a few
  // shape drops; more than that, and than the main lobe's skirt
  // (in_lobe_drop), is a slip deep enough to have lost the beam. A slip
  // inside a dwell splits its fall over two pairs of dwells, so the earlier
  // mean is any of them: the most of mean + R t over them is kept (cdB, t
  // in ms since the probe began; |.| < 2^31 over 4 days of probing at 5 dB/s).
  const int64_t t_ms = int64_t{ctx_.mode_ticks} * 1000 / ctx_.config.tick_hz;
  const int64_t rate = ctx_.config.max_fade_rate_cdb_per_s;
  const int64_t faded_level = int64_t{average_cdbm} + rate * t_ms / 1000;  // this mean, as of the probe's start
  if (has_last_dwell_) {
    if (highest_faded_cdbm_ - faded_level > probe_explains_cdb()) fell_suddenly_ = true;
  }
  highest_faded_cdbm_ = has_last_dwell_ ? std::max(highest_faded_cdbm_, faded_level) : faded_level;
  has_last_dwell_ = true;
}

int32_t VerifyMode::probe_explains_cdb() const {
  return 6 * ctx_.derived.shape_drop_cdb + ctx_.config.in_lobe_drop_cdb;
}

void VerifyMode::relook_after_level_moved() {
  // A fall past the main lobe's skirt (in_lobe_drop) mid-probe may have been
  // a slip: slopes there tell nothing, the beam's shape does, and a clean
  // shape probe that then finds no main beam searches (a fade keeps the
  // beam's shape wherever the reading reads).
  ctx_.relook_pending = true;
  const bool fell_deep = start_level_cdbm_ - ctx_.rsl.filtered_cdbm() > ctx_.config.in_lobe_drop_cdb;
  if (fell_deep) ctx_.fell_deep_mid_probe = true;
  if (!fell_suddenly_) ctx_.relook_for = fell_deep ? VerifyFor::deep_drop : why_;
  // The first spoiled probe is looked at again once the level settles (a
  // slip in building rain is still news). Spoiled again: a level that moves
  // on the time scale of the probe T (this one's duration), as a noisy slow
  // reading on a sidelobe's flank does all day, is waited out: the n-th
  // re-look in a row waits T 2^(n - 2) (at most a day), so a day holds
  // about log2(1 day / T) such probes, not one every T.
  ctx_.spoiled_probes = sat_inc(ctx_.spoiled_probes);
  const uint32_t n = ctx_.spoiled_probes;
  const uint32_t doublings = std::min<uint32_t>(n - 1, 24);  // T < 2^32 ticks: no overflow of 64 bits
  const uint64_t wait = n > 1 ? (uint64_t{ctx_.mode_ticks} << doublings) / 2 : 0;
  ctx_.relook_wait_ticks = static_cast<uint32_t>(std::min<uint64_t>(wait, uint64_t{86400} * ctx_.config.tick_hz));
  next_.to_monitor(n > 1 ? AlignReason::level_moved_again : AlignReason::level_moved_during_probe);
}

void VerifyMode::note_slip_during_probe() {
  ctx_.sudden_start = true;
  ctx_.sudden_deep = true;
  ctx_.relook_for = VerifyFor::deep_drop;
}

void VerifyMode::move_axis(int32_t q_mdeg) {
  ctx_.go_axis(axis_, q_mdeg);
  dwell_.after_move();
  down_ticks_ = 0;
}

void VerifyMode::update() {
  // A slip mid-probe onto the detector's floor that the dwells' means split
  // or miss (a slow reading, the probe judged before a dwell after the fall):
  // the level fell there faster than any fade, by more than the probe's own
  // positions and the main lobe's skirt explain (note_dwell()'s bound). At
  // the floor nothing reads again to be probed (the monitor's re-look waits
  // for the reading), so this is the probe's only chance to tell; a fall
  // that still reads is probed again once it settles, as any.
  int32_t before_cdbm = 0;
  int32_t fall_cdb = 0;
  if (!fell_suddenly_ && ctx_.fell_faster_than_fades(before_cdbm, fall_cdb) &&
      fall_cdb > probe_explains_cdb() && before_cdbm - fall_cdb <= RslMonitor::floor_band_top_cdbm(ctx_.rsl.config())) {
    fell_suddenly_ = true;
  }
  if (why_ == VerifyFor::slow_drop) update_slope_probe();
  else update_shape_probe();
}

void VerifyMode::update_slope_probe() {
  // Per axis three averaged readings at +d, -d, +d, then back:
  // ((R1 + R3) / 2 - R2) / 2d is the slope with a level that changes steadily
  // in time (rain building) cancelled.
  const int32_t probe = ctx_.derived.slope_probe_mdeg;
  const uint32_t samples = ctx_.derived.slope_probe_samples;
  const uint32_t settle_ticks = ctx_.ms_to_ticks(ctx_.derived.settle_ms);
  int32_t average = 0;
  switch (stage_) {
    case Stage::start:
      axis_ = second_pass_ ? other_axis(axis_) : ctx_.motion.connected_axis();
      origin_mdeg_ = ctx_.motion.angle_mdeg(axis_);
      if (!second_pass_) start_level_cdbm_ = ctx_.rsl.filtered_cdbm();
      move_axis(origin_mdeg_ + probe);
      stage_ = Stage::plus;
      break;
    case Stage::plus:
      if (side_took_link_down(start_level_cdbm_, Cut::slope, 1)) break;
      if (!dwell_.update(ctx_.motion, ctx_.rsl, settle_ticks, samples, average)) return;
      bounded_ = bounded_ || dwell_.bounded();
      note_dwell(average);
      plus_cdbm_ = average;
      move_axis(origin_mdeg_ - probe);
      stage_ = Stage::minus;
      break;
    case Stage::minus:
      if (side_took_link_down(start_level_cdbm_, Cut::slope, -1)) break;
      if (!dwell_.update(ctx_.motion, ctx_.rsl, settle_ticks, samples, average)) return;
      bounded_ = bounded_ || dwell_.bounded();
      note_dwell(average);
      minus_cdbm_ = average;
      move_axis(origin_mdeg_ + probe);
      stage_ = Stage::plus_again;
      break;
    case Stage::plus_again: {
      if (side_took_link_down(start_level_cdbm_, Cut::slope, 1)) break;
      if (!dwell_.update(ctx_.motion, ctx_.rsl, settle_ticks, samples, average)) return;
      bounded_ = bounded_ || dwell_.bounded();
      note_dwell(average);
      const std::size_t a = hal::index(axis_);
      slope_cdb_per_deg_[a] = static_cast<int32_t>((int64_t{plus_cdbm_} + average - 2 * int64_t{minus_cdbm_}) * 1000 /
                                                   (4 * int64_t{probe}));
      ctx_.sweep_direction[a] = slope_cdb_per_deg_[a] < 0 ? -1 : 1;
      move_axis(origin_mdeg_);
      stage_ = Stage::judge;
      break;
    }
    case Stage::judge: {
      if (ctx_.motion.moving()) return;
      // The axis just probed, and on the second pass the other one too.
      const std::size_t probed = hal::index(axis_);
      const int64_t g_probed = slope_cdb_per_deg_[probed];
      const int64_t g_other = second_pass_ ? slope_cdb_per_deg_[1 - probed] : 0;
      const auto slope = static_cast<int32_t>(isqrt(static_cast<uint64_t>(g_probed * g_probed + g_other * g_other)));
      const bool level_moved = abs32(ctx_.rsl.filtered_cdbm() - start_level_cdbm_) > 2 * ctx_.level_band_cdb();
      if (fell_suddenly_) note_slip_during_probe();
      if (level_moved || (bounded_ && fell_suddenly_)) {  // a fall onto the floor during the probe included
        relook_after_level_moved();
      } else if (bounded_) {
        conclude_below_range();
      } else if (slope >= ctx_.derived.slope_needed_cdb_per_deg) {
        next_.to_peak(AlignReason::slope_mispointing);
      } else if (!second_pass_) {
        second_pass_ = true;  // the other axis
        stage_ = Stage::start;
      } else {
        conclude_on_peak(start_level_cdbm_, true, AlignReason::slope_on_peak_reference,
                         AlignReason::slope_fade,
                         AlignReason::slope_beyond);
      }
      break;
    }
    case Stage::back: {
      // Cut short where the link went down: the centre once more.
      if (!dwell_.update(ctx_.motion, ctx_.rsl, settle_ticks, samples, average)) return;
      bounded_ = bounded_ || dwell_.bounded();
      if (!has_last_dwell_) {  // cut in the first dwell: the level where the probe began, at its start
        has_last_dwell_ = true;
        highest_faded_cdbm_ = start_level_cdbm_;
      }
      note_dwell(average);  // a slip mid-probe takes the link down at the centre too
      if (fell_suddenly_) note_slip_during_probe();
      // As the probe's judge: a fall onto the floor is looked at again once
      // it reads (a rain step falls as fast as a slip), a floor alone is a
      // bound (no blind search).
      const bool moved = abs32(average - start_level_cdbm_) > 2 * ctx_.level_band_cdb() || average < ctx_.link_up_cdbm();
      if (moved || (bounded_ && fell_suddenly_)) {
        relook_after_level_moved();  // the level itself moved (or fell) meanwhile: not the side's doing
        return;
      }
      if (bounded_) {
        conclude_below_range();
        return;
      }
      // The side dropped at least the margin shown (cut_drop_shown_cdb()); of
      // that the main beam's curvature explains k d^2, the rest is a slope
      // of at least (shown - k d^2) / d. Worth peaking if that is beyond the
      // slope needed; else the margin is too small to tell anything here.
      const int64_t d = probe;
      const int64_t curvature_drop = int64_t{ctx_.curvature_cdb_per_deg2()} * d * d / 1000000;
      const int64_t slope_shown = (cut_drop_shown_cdb(start_level_cdbm_) - curvature_drop) * 1000 / d;
      if (slope_shown >= ctx_.derived.slope_needed_cdb_per_deg) {
        ctx_.sweep_direction[hal::index(axis_)] = -cut_sign_;  // away from the side that went down
        next_.to_peak(AlignReason::slope_mispointing);
      } else {
        conclude_link_at_risk();
      }
      return;
    }
    default:
      return;
  }
  if (cut_ != Cut::none && stage_ != Stage::judge) {  // a side took the link down: back to the centre
    move_axis(origin_mdeg_);
    stage_ = Stage::back;
  }
}

void VerifyMode::update_shape_probe() {
  // Per axis six averaged readings at 0, +d, -d, +2d, -2d, 0, each mean's
  // time known, so the drift of the level over the probe (the two centre
  // readings) is taken out of every comparison. On the main beam the sides
  // drop k d^2 and k (2d)^2: shape_drop and four times it. A flat floor drops
  // neither; a sidelobe or a scatter ripple (lobes about lambda / D apart, a
  // little under one HPBW) drops at d but not four times as much at 2d. The
  // +-d pair alone already rules out a floor or a narrow lobe: then the probe
  // ends there, without going out to 2d (off the beam, that may be a null).
  static constexpr int32_t kOffsets[6] = {0, 1, -1, 2, -2, 0};  // in units of d
  static constexpr Stage kNext[6] = {Stage::plus, Stage::minus, Stage::plus_far, Stage::minus_far, Stage::back, Stage::judge};
  const int32_t probe = ctx_.derived.shape_probe_mdeg;
  const uint32_t samples = ctx_.derived.shape_probe_samples;
  int32_t average = 0;
  if (stage_ >= Stage::cross_plus) {
    update_cross_probe();
    return;
  }
  if (stage_ == Stage::start) {
    axis_ = second_pass_ ? other_axis(axis_) : ctx_.motion.connected_axis();
    origin_mdeg_ = ctx_.motion.angle_mdeg(axis_);
    cut_ = Cut::none;
    if (!second_pass_) {
      start_level_cdbm_ = ctx_.rsl.filtered_cdbm();
      centre_q_mdeg_[0] = ctx_.motion.angle_mdeg(hal::Axis::q1);
      centre_q_mdeg_[1] = ctx_.motion.angle_mdeg(hal::Axis::q2);
    }
    dwell_.here();  // the first mean where the mount is
    stage_ = Stage::centre;
    return;
  }
  if (stage_ != Stage::judge) {
    const bool far = stage_ == Stage::plus_far || stage_ == Stage::minus_far;
    const bool side = far || stage_ == Stage::plus || stage_ == Stage::minus;
    const int32_t sign = stage_ == Stage::plus || stage_ == Stage::plus_far ? 1 : -1;
    if (side && side_took_link_down(levels_cdbm_[0], far ? Cut::outer : Cut::inner, sign)) {
      // Back to the centre for its level once more; the pass is judged on
      // what the cut told (judge_cut()).
      move_axis(origin_mdeg_);
      stage_ = Stage::back;
      inner_only_ = true;
      return;
    }
    if (!dwell_.update(ctx_.motion, ctx_.rsl, ctx_.ms_to_ticks(ctx_.derived.settle_ms), samples, average)) return;
    const std::size_t i = stage_ == Stage::centre      ? 0
                          : stage_ == Stage::plus      ? 1
                          : stage_ == Stage::minus     ? 2
                          : stage_ == Stage::plus_far  ? 3
                          : stage_ == Stage::minus_far ? 4
                                                       : 5;
    levels_cdbm_[i] = average;
    bounded_ = bounded_ || dwell_.bounded();
    note_dwell(average);
    stage_ = kNext[i];
    if (bounded_) {  // no shape to measure with a bound: back to the centre, judged below range
      move_axis(origin_mdeg_);
      stage_ = Stage::judge;
      return;
    }
    if (i == 2 && (near_drop_rules_out_main_beam() || outer_pair_risks_link())) {
      // Not out to 2d: the +-d pair already rules out the main beam, or the
      // outer pair would take the link down (sparing it, then searching
      // blind, would take it down for far longer). The centre once more
      // gives the level's drift (a fall fast enough fakes the rough rule),
      // and the +-d pair judges alone.
      move_axis(origin_mdeg_);
      stage_ = Stage::back;
      inner_only_ = true;
      return;
    }
    if (i < 5) move_axis(origin_mdeg_ + kOffsets[i + 1] * probe);
    return;
  }
  if (bounded_ && ctx_.motion.moving()) return;  // back at the centre first
  // After a peak that ended far below the reference a sidelobe is the
  // suspicion, and a far sidelobe or a scatter ripple can pass the inner
  // pair's test: only the outer pair tells it from the main beam.
  const Shape shape = bounded_                                    ? Shape::below_range
                      : cut_ != Cut::none                         ? judge_cut()
                      : inner_only_ && why_ == VerifyFor::peak_end ? Shape::not_main_beam
                      : inner_only_                               ? judge_inner_pair()
                                                                  : judge_shape();
  // A peak that follows (now, or after a search that sees the beam at once)
  // first sweeps this axis towards its higher side: the outer pair's, or
  // the inner one's if the probe stopped there.
  const bool outer = !inner_only_;
  ctx_.sweep_direction[hal::index(axis_)] =
      cut_ == Cut::inner ? -cut_sign_  // away from the side that went down (the other one was not read)
      : (outer ? levels_cdbm_[3] >= levels_cdbm_[4] : levels_cdbm_[1] >= levels_cdbm_[2]) ? 1 : -1;
  pass_near_drop_cdb_[second_pass_ ? 1 : 0] = near_drop_cdb();
  inner_judged_ = inner_judged_ || inner_only_;
  inner_only_ = false;
  if (fell_suddenly_) note_slip_during_probe();
  act_on(shape);
}

void VerifyMode::act_on(Shape shape) {
  switch (shape) {
    case Shape::below_range:
      if (ctx_.beam_may_have_left()) {
        // A sudden deep fall to the floor: the beam left (no rain falls that fast).
        next_.to_acquire(ctx_.searching, AlignReason::probe_below_range_searching);
      } else {
        conclude_below_range();
      }
      break;
    case Shape::level_moved:
      relook_after_level_moved();
      break;
    case Shape::link_at_risk:
      conclude_link_at_risk();
      break;
    case Shape::not_main_beam: {
      const bool shallow_step = ctx_.sudden_start && !ctx_.sudden_deep && !ctx_.started_far_below && !ctx_.searching;
      if (shallow_step && why_ == VerifyFor::peak_end) {
        // A shallow step left the mount on the main lobe, so the peak that
        // ended here lies on its flank (noise led it astray: once more from
        // here) or in a fade: no blind search either way.
        if (!ctx_.shape_rechecked) {
          ctx_.shape_rechecked = true;
          next_.to_peak(AlignReason::probe_shallow_peaking_again);
        } else {
          conclude_on_peak(ctx_.rsl.filtered_cdbm(), false, AlignReason::probe_shallow,
                           AlignReason::probe_shallow_fade,
                           AlignReason::probe_shallow_fade);
        }
        break;
      }
      const bool slow = !ctx_.sudden_start && !ctx_.started_far_below && !ctx_.searching && !ctx_.fell_deep_mid_probe;
      if (slow && !ctx_.fell_fast_deep) {
        // A slow drop is a fade or a drift; a drift never left the main beam
        // unnoticed (the alarm is 0.8 dB). No blind search on a slow drop:
        // a rain fade below the threshold looks flat too.
        conclude_on_peak(ctx_.rsl.filtered_cdbm(), false, AlignReason::probe_slow_drop,
                         AlignReason::probe_slow_drop_fade,
                         AlignReason::probe_slow_drop_fade);
        break;
      }
      // A drop the step rules called slow in noise, that the monitor saw
      // fall faster than any fade and past the main lobe's skirt
      // (ctx_.fell_fast_deep), is the unseen step's: with no main-beam shape
      // where the peak ended, a sidelobe. A search, as after a sudden deep
      // drop (with the link up, the guarded row first).
      next_.to_acquire(ctx_.searching, slow                         ? AlignReason::probe_fast_fall_searching
                                       : why_ == VerifyFor::peak_end ? AlignReason::probe_sidelobe_searching
                                                                     : AlignReason::probe_not_main_beam);
      break;
    }
    case Shape::mispointed:
      if (why_ == VerifyFor::peak_end) ctx_.shape_rechecked = true;
      next_.to_peak(AlignReason::probe_mispointed);
      break;
    case Shape::on_peak:
      if (!second_pass_) {
        second_pass_ = true;
        stage_ = Stage::start;
        break;
      }
      if (inner_judged_ && !cross_checked_) {
        begin_cross_probe();
        break;
      }
      conclude_on_peak((levels_cdbm_[0] + levels_cdbm_[5]) / 2, true, AlignReason::probe_on_peak_reference,
                       AlignReason::probe_on_peak_fade,
                       AlignReason::probe_on_peak_beyond);
      break;
  }
}

int32_t VerifyMode::near_drop_cdb() const {
  // Centre mean less the +-d pair's. The inner-only probe took the centre
  // again right after the pair (dwells 0 and 3 around 1 and 2: the same mean
  // time, no drift to take out); the full probe's centres (0 and 5) lie one
  // dwell after the pair's mean time, a fifth of their drift (judge_shape()).
  const int32_t* r = levels_cdbm_;
  const int64_t drift = int64_t{r[5]} - r[0];
  const int64_t sum = int64_t{r[0]} + r[5] - r[1] - r[2];
  return sat_i32(inner_only_ ? sum / 2 : sum / 2 - drift / 5);
}

int32_t VerifyMode::cross_offset_mdeg() const { return ctx_.derived.shape_probe_mdeg / 2; }

uint32_t VerifyMode::cross_samples() const {
  // Half as many again as the shape probe's: the pair at d / 2 sees a quarter
  // of the curvature the axis pairs see (judge_cross()), and more would make
  // the probe outlast the fades it must see through.
  return ctx_.derived.shape_probe_samples * 3 / 2;
}

void VerifyMode::begin_cross_probe() {
  // Both passes found the peak's curvature, but one on its inner pair alone,
  // and a sidelobe ring crossed at an angle phi passes that test on both
  // axes: it drops k_r d^2 cos^2 phi along one and k_r d^2 sin^2 phi along
  // the other, a beam-like pair (both in the band for phi of 27-63 deg). The
  // ring shows in the cross term of the curvature, which a round beam on its
  // peak lacks. With H = [[e1, c], [c, e2]] the drops in units of d, the
  // diagonal pair (+a, +a), (-a, -a), a = d / 2, drops (e1 + e2 + 2c) / 4:
  // m / 2 on the main beam (m the axes' mean drop), m / 2 +- (m / 2) sin 2 phi
  // on a ring (c = +-(k_r d^2 / 2) sin 2 phi, e1 + e2 = k_r d^2). At d / 2
  // the ring's deeper diagonal drops m at most: no deeper than the inner
  // pair already went, so no nearer the receiver threshold.
  const int32_t a = cross_offset_mdeg();
  move_both(centre_q_mdeg_[0] + a, centre_q_mdeg_[1] + a);
  stage_ = Stage::cross_plus;
}

void VerifyMode::move_both(int32_t q1_mdeg, int32_t q2_mdeg) {
  ctx_.go(q1_mdeg, q2_mdeg);
  dwell_.after_move();
  down_ticks_ = 0;
}

void VerifyMode::update_cross_probe() {
  int32_t average = 0;
  if (stage_ != Stage::cross_back && side_took_link_down(levels_cdbm_[5], Cut::cross, 1)) {
    move_both(centre_q_mdeg_[0], centre_q_mdeg_[1]);  // the centre again, judged in judge_cross()
    stage_ = Stage::cross_back;
    return;
  }
  if (!dwell_.update(ctx_.motion, ctx_.rsl, ctx_.ms_to_ticks(ctx_.derived.settle_ms), cross_samples(), average)) {
    return;
  }
  bounded_ = bounded_ || dwell_.bounded();
  note_dwell(average);
  switch (stage_) {
    case Stage::cross_plus:
      cross_cdbm_[0] = average;
      move_both(centre_q_mdeg_[0] - cross_offset_mdeg(), centre_q_mdeg_[1] - cross_offset_mdeg());
      stage_ = Stage::cross_minus;
      return;
    case Stage::cross_minus:
      cross_cdbm_[1] = average;
      move_both(centre_q_mdeg_[0], centre_q_mdeg_[1]);
      stage_ = Stage::cross_back;
      return;
    default:
      break;
  }
  cross_cdbm_[2] = average;
  cross_checked_ = true;
  if (fell_suddenly_) note_slip_during_probe();
  act_on(bounded_ ? Shape::below_range : judge_cross());
}

VerifyMode::Shape VerifyMode::judge_cross() const {
  // The centre before (the second pass's last dwell) and after the pair:
  // their mean time is the pair's, so a steady drift cancels, and the pair's
  // symmetric offsets cancel any residual slope.
  // The pair measures a quarter of the curvature: a level that moved by half
  // the axis drop over it (a fade's bend is then a good part of what is
  // measured) leaves the passes' verdict standing. The pair is a veto on a
  // ring, and a fade that keeps moving would otherwise be probed again and
  // again, or searched.
  const int64_t before = levels_cdbm_[5];
  const int64_t after = cross_cdbm_[2];
  const int64_t expected = ctx_.derived.shape_drop_cdb;
  if (2 * (after - before) > expected || 2 * (before - after) > expected) return Shape::on_peak;
  const int64_t axes_mean = (int64_t{pass_near_drop_cdb_[0]} + pass_near_drop_cdb_[1]) / 2;
  if (cut_ == Cut::cross) {
    // A diagonal dwell took the link down: it dropped at least the margin
    // shown. The main beam's diagonal drops m / 2, within m / 5 of it (the
    // band below): beyond m / 2 + m / 5 it is a ring; within, the passes'
    // verdict stands.
    const int64_t shown = cut_drop_shown_cdb(static_cast<int32_t>(std::min(before, after)));
    return shown > axes_mean / 2 + axes_mean / 5 ? Shape::not_main_beam : Shape::on_peak;
  }
  const int64_t drop = (before + after - cross_cdbm_[0] - cross_cdbm_[1]) / 2;
  // A ring is off m / 2 by 0.4 m or more (|sin 2 phi| >= 0.8); the drop's
  // rms is about m / 12 (four means of 1.5 times the shape probe's readings;
  // a mean of the shape probe's count has m / 10): m / 5 lies 2.4 rms from
  // either (a far-end turn called a ring, or a ring missed: under 1 % each).
  const int64_t off = drop - axes_mean / 2;
  return off > axes_mean / 5 || off < -axes_mean / 5 ? Shape::not_main_beam : Shape::on_peak;
}

void VerifyMode::conclude_below_range() {
  // The level came down slowly to the detector's floor: a fade beyond the
  // reading's range, or a beam lost behind one. Nothing here can tell, so
  // no blind search; once the reading is back in range and settled, the
  // slow drop is probed as any other (the monitor's re-look waits for that).
  conclude_on_peak(ctx_.rsl.filtered_cdbm(), false, AlignReason::below_range_nothing,
                   AlignReason::below_range_slow_drop,
                   AlignReason::below_range_slow_drop);
  ctx_.relook_pending = true;
  ctx_.relook_for = VerifyFor::slow_drop;
}

bool VerifyMode::near_drop_rules_out_main_beam() const {
  // Centre at t0, sides at t1 and t2: a level falling fast would bias this
  // half-probe, so it only ever rules out (wide bands), never rules in.
  // After a sudden deep drop the question is only whether the beam left
  // (a search) or the loss lies beyond the mount (the far end: the mount on
  // its peak, the inner pair in judge_inner_pair()'s band, expected / 2 ..
  // 2 expected). A pair outside that band is judged on the centre once more
  // (the drift taken out exactly, as judge_inner_pair() does) rather than
  // the outer pair: two moves of 2d and two dwells saved, and a pair the
  // drift brings back into the band is judged on the main beam's terms
  // there (the diagonal pair then checks it, begin_cross_probe()). A peak's
  // end keeps the outer pair for this: a sidelobe near its top can drop in
  // the band's neighbourhood, and so does a start far below the reference
  // (no step seen: the mount may be anywhere on the beam). So does a re-look
  // after a probe the level spoiled: that level moves on the probe's time
  // scale, and the full probe's longer baseline (five dwells) tells it
  // moving where the inner pair's three would not.
  const int32_t* r = levels_cdbm_;
  const int64_t near_drop = int64_t{r[0]} - (int64_t{r[1]} + r[2]) / 2;
  const int64_t expected = ctx_.derived.shape_drop_cdb;
  const bool slip = why_ == VerifyFor::deep_drop && ctx_.sudden_start && ctx_.sudden_deep && ctx_.spoiled_probes == 0;
  if (slip) return near_drop < expected / 2 || near_drop > 2 * expected;
  return near_drop < -expected || near_drop > 4 * expected;
}

bool VerifyMode::outer_pair_risks_link() const {
  // With the link up in a fade the margin left may be small: where an inner
  // reading lies less than the main beam's further drop out to 2d (3 k d^2,
  // the shape's own bound 6 k d^2 with room) above the receiver threshold,
  // the outer reading on that side could take the link down (a null lies
  // beyond). The probe ends there; its verdict is the cut-short one.
  if (ctx_.config.fade_margin_cdb <= 0) return false;  // the plan's margin unknown: nothing to guard
  const int32_t* r = levels_cdbm_;
  const int64_t up = ctx_.link_up_cdbm();
  if (r[0] < up) return false;  // down already: nothing to lose
  const int64_t lowest_inner = r[1] < r[2] ? r[1] : r[2];
  return lowest_inner - 6 * int64_t{ctx_.derived.shape_drop_cdb} < up;
}

VerifyMode::Shape VerifyMode::judge_shape() const {
  // Dwell i at time i (0 .. 5): the centre's mean at 2.5, the +-d pair's at
  // 1.5, the +-2d pair's at 3.5; with the drift tau per dwell from the two
  // centre readings, each drop is corrected by its pair's time offset.
  const int32_t* r = levels_cdbm_;
  const int64_t expected = ctx_.derived.shape_drop_cdb;
  // The level's own change over the probe (five dwells): more than the drop
  // being measured and the comparison means nothing.
  const int64_t drift = int64_t{r[5]} - r[0];
  if (drift > expected || drift < -expected) return Shape::level_moved;
  const int64_t centre2 = int64_t{r[0]} + r[5];
  const int64_t near_drop = near_drop_cdb();  // at +-d
  const int64_t far_drop = (centre2 - r[3] - r[4]) / 2 + drift / 5;   // at +-2d
  // Each drop's rms is that of one level's mean, expected / 10: the bands are
  // 5 rms wide or more. The main beam's far drop is four times its near one
  // (a parabola); a ripple's is not.
  if (near_drop < expected / 2 || near_drop > 2 * expected) return Shape::not_main_beam;
  if (far_drop < 5 * expected / 2 || far_drop > 6 * expected) return Shape::not_main_beam;
  if (far_drop < 3 * near_drop || far_drop > 6 * near_drop) return Shape::not_main_beam;
  // Least-squares slope over x = -2d, -d, d, 2d: (2 (R2d+ - R2d-) + (Rd+ - Rd-)) / 10d;
  // each pair's later reading is one dwell later, so 3 tau is added back.
  const int64_t slope = (2 * (int64_t{r[3]} - r[4]) + (int64_t{r[1]} - r[2]) + 3 * drift / 5) * 1000 /
                        (10 * int64_t{ctx_.derived.shape_probe_mdeg});
  const int64_t needed = ctx_.derived.slope_needed_cdb_per_deg;
  return slope >= needed || slope <= -needed ? Shape::mispointed : Shape::on_peak;
}

VerifyMode::Shape VerifyMode::judge_cut() const {
  // A side dwell read the link down and was cut short; the centre was read
  // again after it. A level that moved by more than the drop being measured
  // between the two centre readings, or a link down at the centre too, is
  // the level's own change (a fade, a slip mid-probe), not the side's.
  const int32_t* r = levels_cdbm_;
  const int64_t expected = ctx_.derived.shape_drop_cdb;
  const int64_t drift = int64_t{r[5]} - r[0];
  if (drift > expected || drift < -expected || r[5] < ctx_.link_up_cdbm()) return Shape::level_moved;
  // The side dropped at least the margin shown. The main beam drops at most
  // 2 shape_drop at +-d and 6 shape_drop at +-2d (the bands of
  // judge_inner_pair() and judge_shape()): beyond that, not the main beam.
  // Within it, the outer pair's cut leaves the inner pair to judge alone (as
  // outer_pair_risks_link()); an inner one leaves no verdict that keeps the
  // link up but "too near its threshold to tell".
  const int64_t shown = cut_drop_shown_cdb(std::min(r[0], r[5]));
  if (cut_ == Cut::outer) return shown > 6 * expected ? Shape::not_main_beam : judge_inner_pair();
  return shown > 2 * expected ? Shape::not_main_beam : Shape::link_at_risk;
}

VerifyMode::Shape VerifyMode::judge_inner_pair() const {
  // Dwells 0 (centre), 1 (+d), 2 (-d), then the centre again (kept as the
  // sixth level, taken third): the centres' mean time is the pair's, so the
  // drift cancels in the drop. The
  // main beam drops shape_drop at +-d (the band as in judge_shape). A
  // sidelobe or a ripple is a lobe about lambda / D between nulls, under one
  // HPBW: near its top it drops 4 times as much at d (10 log cos^-2(pi d /
  // w) against 12 (d / HPBW)^2), out of the band. The pair's slope tells
  // whether the mount is mispointed, its later reading corrected by the
  // drift per dwell (a third of it: three dwells from centre to centre).
  const int32_t* r = levels_cdbm_;
  const int64_t expected = ctx_.derived.shape_drop_cdb;
  const int64_t drift = int64_t{r[5]} - r[0];
  if (drift > expected || drift < -expected) return Shape::level_moved;
  const int64_t near_drop = near_drop_cdb();
  if (near_drop < expected / 2 || near_drop > 2 * expected) return Shape::not_main_beam;
  const int64_t slope = (int64_t{r[1]} - r[2] + drift / 3) * 1000 / (2 * int64_t{ctx_.derived.shape_probe_mdeg});
  const int64_t needed = ctx_.derived.slope_needed_cdb_per_deg;
  return slope >= needed || slope <= -needed ? Shape::mispointed : Shape::on_peak;
}

}  // namespace aa::fw
