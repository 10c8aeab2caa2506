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
  cut_short_ = false;
  bounded_ = false;
}

void VerifyMode::move_axis(int32_t q_mdeg) {
  ctx_.go_axis(axis_, q_mdeg);
  dwell_.after_move();
}

void VerifyMode::update() {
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
      if (!dwell_.update(ctx_.motion, ctx_.rsl, settle_ticks, samples, average)) return;
      bounded_ = bounded_ || dwell_.bounded();
      plus_cdbm_ = average;
      move_axis(origin_mdeg_ - probe);
      stage_ = Stage::minus;
      break;
    case Stage::minus:
      if (!dwell_.update(ctx_.motion, ctx_.rsl, settle_ticks, samples, average)) return;
      bounded_ = bounded_ || dwell_.bounded();
      minus_cdbm_ = average;
      move_axis(origin_mdeg_ + probe);
      stage_ = Stage::plus_again;
      break;
    case Stage::plus_again: {
      if (!dwell_.update(ctx_.motion, ctx_.rsl, settle_ticks, samples, average)) return;
      bounded_ = bounded_ || dwell_.bounded();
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
      if (level_moved) {  // a fall onto the floor during the probe included
        ctx_.relook_pending = true;
        ctx_.relook_for = why_;
        next_.to_monitor("the level moved during the probe: looking again once it settles");
      } else if (bounded_) {
        conclude_below_range();
      } else if (slope >= ctx_.derived.slope_needed_cdb_per_deg) {
        next_.to_peak("probe slope shows mispointing: peaking");
      } else if (!second_pass_) {
        second_pass_ = true;  // the other axis
        stage_ = Stage::start;
      } else {
        conclude_on_peak(start_level_cdbm_, true, "both sides alike: on the peak, the reference measured",
                         "both sides alike: a fade, not chasing it",
                         "both sides alike: on our peak, the loss lies beyond this mount");
      }
      break;
    }
    default:
      break;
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
  if (stage_ == Stage::start) {
    axis_ = second_pass_ ? other_axis(axis_) : ctx_.motion.connected_axis();
    origin_mdeg_ = ctx_.motion.angle_mdeg(axis_);
    dwell_.here();  // the first mean where the mount is
    stage_ = Stage::centre;
    return;
  }
  if (stage_ != Stage::judge) {
    if (!dwell_.update(ctx_.motion, ctx_.rsl, ctx_.ms_to_ticks(ctx_.derived.settle_ms), samples, average)) return;
    const std::size_t i = stage_ == Stage::centre      ? 0
                          : stage_ == Stage::plus      ? 1
                          : stage_ == Stage::minus     ? 2
                          : stage_ == Stage::plus_far  ? 3
                          : stage_ == Stage::minus_far ? 4
                                                       : 5;
    levels_cdbm_[i] = average;
    bounded_ = bounded_ || dwell_.bounded();
    stage_ = kNext[i];
    if (bounded_) {  // no shape to measure with a bound: back to the centre, judged below range
      move_axis(origin_mdeg_);
      stage_ = Stage::judge;
      return;
    }
    if (i == 2 && (near_drop_rules_out_main_beam() || outer_pair_risks_link())) {
      move_axis(origin_mdeg_);
      stage_ = Stage::judge;
      cut_short_ = true;
      return;
    }
    if (i < 5) move_axis(origin_mdeg_ + kOffsets[i + 1] * probe);
    return;
  }
  if ((cut_short_ || bounded_) && ctx_.motion.moving()) return;  // back at the centre first
  const Shape shape = bounded_ ? Shape::below_range : cut_short_ ? Shape::not_main_beam : judge_shape();
  // A peak that follows (now, or after a search that sees the beam at once)
  // first sweeps this axis towards its higher side: the outer pair's, or
  // the inner one's if the probe stopped there.
  const bool outer = !cut_short_;
  ctx_.sweep_direction[hal::index(axis_)] =
      (outer ? levels_cdbm_[3] >= levels_cdbm_[4] : levels_cdbm_[1] >= levels_cdbm_[2]) ? 1 : -1;
  cut_short_ = false;
  switch (shape) {
    case Shape::below_range:
      if (ctx_.sudden_start || ctx_.started_far_below || ctx_.searching) {
        // A sudden fall to the floor: the beam left (no rain falls that fast).
        next_.to_acquire(ctx_.searching, "probe: the reading is below its range here: searching");
      } else {
        conclude_below_range();
      }
      break;
    case Shape::level_moved:
      ctx_.relook_pending = true;
      ctx_.relook_for = why_;
      next_.to_monitor("the level moved during the probe: looking again once it settles");
      break;
    case Shape::not_main_beam:
      if (!ctx_.sudden_start && !ctx_.started_far_below && !ctx_.searching) {
        // A slow drop is a fade or a drift; a drift never left the main beam
        // unnoticed (the alarm is 0.8 dB). No blind search on a slow drop:
        // a rain fade below the threshold looks flat too.
        conclude_on_peak(ctx_.rsl.filtered_cdbm(), false, "probe: no main-beam shape, the drop came slowly",
                         "probe: no main-beam shape, but the drop came slowly: a fade, no blind search",
                         "probe: no main-beam shape, but the drop came slowly: a fade, no blind search");
        break;
      }
      next_.to_acquire(ctx_.searching, why_ == VerifyFor::peak_end ? "probe: a sidelobe, not the main beam: searching"
                                                                   : "probe: not on the main beam: searching");
      break;
    case Shape::mispointed:
      if (why_ == VerifyFor::peak_end) ctx_.shape_rechecked = true;
      next_.to_peak("probe: on the main beam, mispointed: peaking");
      break;
    case Shape::on_peak:
      if (!second_pass_) {
        second_pass_ = true;
        stage_ = Stage::start;
        break;
      }
      conclude_on_peak((levels_cdbm_[0] + levels_cdbm_[5]) / 2, true, "probe: on the main beam's peak, the reference measured",
                       "probe: on the main beam's peak: a fade, not chasing it",
                       "probe: on our own peak after a sudden drop: the loss lies beyond this mount (far end?)");
      break;
  }
}

void VerifyMode::conclude_below_range() {
  // The level came down slowly to the detector's floor: a fade beyond the
  // reading's range, or a beam lost behind one. Nothing here can tell, so
  // no blind search; once the reading is back in range and settled, the
  // slow drop is probed as any other (the monitor's re-look waits for that).
  conclude_on_peak(ctx_.rsl.filtered_cdbm(), false, "below the reading's range: nothing to measure",
                   "below the reading's range after a slow drop: a fade or a lost beam, probing once it reads again",
                   "below the reading's range after a slow drop: a fade or a lost beam, probing once it reads again");
  ctx_.relook_pending = true;
  ctx_.relook_for = VerifyFor::slow_drop;
}

bool VerifyMode::near_drop_rules_out_main_beam() const {
  // Centre at t0, sides at t1 and t2: a level falling fast would bias this
  // half-probe, so it only ever rules out (wide bands), never rules in.
  const int32_t* r = levels_cdbm_;
  const int64_t near_drop = int64_t{r[0]} - (int64_t{r[1]} + r[2]) / 2;
  const int64_t expected = ctx_.derived.shape_drop_cdb;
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
  const int64_t threshold = int64_t{ctx_.rsl.config().expected_rsl_cdbm} - ctx_.config.fade_margin_cdb;
  const int64_t up = threshold + AlignContext::kLinkUpGuardCdb;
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
  const int64_t near_drop = (centre2 - r[1] - r[2]) / 2 - drift / 5;  // at +-d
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

}  // namespace aa::fw
