#include "aa/fw/alignment.hpp"

#include <algorithm>
#include <cstdint>

#include "aa/fw/isqrt.hpp"

namespace aa::fw {
namespace {

constexpr hal::Axis other(hal::Axis axis) { return axis == hal::Axis::q1 ? hal::Axis::q2 : hal::Axis::q1; }
constexpr std::size_t idx(hal::Axis axis) { return hal::index(axis); }
int32_t abs32(int32_t v) { return v < 0 ? -v : v; }

}  // namespace

ConfigError AlignmentSupervisor::check_config(const Config& c) {
  return first_error(
      {check_range("tick_hz", c.tick_hz, 10, 1000), check_range("beamwidth_mdeg", c.beamwidth_mdeg, kMinBeamwidthMdeg, kMaxBeamwidthMdeg),
       check_range("peak_sweep_mdeg", c.peak_sweep_mdeg, 1, INT32_MAX),
       check_range("search_step_mdeg", c.search_step_mdeg, 1, c.beamwidth_mdeg / 2 + 1),
       check_range("soft_limit_mdeg", c.soft_limit_mdeg, 1, INT32_MAX),
       // The angle history must reach back over the reading's lag: ms_to_ticks(lag) <= kHistory - 1.
       check(uint64_t{c.rsl_lag_ms} * c.tick_hz > (kHistory - 1) * 1000, "rsl_lag_ms",
             "is longer than the firmware's angle history holds, at most", c.rsl_lag_ms,
             static_cast<uint32_t>((kHistory - 1) * 1000 / std::max<uint32_t>(c.tick_hz, 1))),
       check_range("max_peak_rounds", c.max_peak_rounds, 1, UINT32_MAX),
       check_range("rsl_update_hz", c.rsl_update_hz, 1, 1000), check_range("agc_tau_ms", c.agc_tau_ms, 0, 10000),
       check_range("noise_cdb", c.noise_cdb, 0, 1000), check_range("resolution_cdb", c.resolution_cdb, 0, 500)});
}

const char* align_mode_name(int8_t mode) {
  static constexpr const char* kNames[kAlignModeCount] = {"monitor", "verify", "peak",  "acquire",
                                                          "hold",    "manual", "fault", "parked"};
  return mode >= 0 && mode < kAlignModeCount ? kNames[mode] : "?";
}

hal::Status AlignmentSupervisor::configure(const Config& config) {
  if (!check_config(config).ok()) return hal::Status::out_of_range;
  config_ = config;
  configured_ = true;
  noise_.reset(config.noise_cdb);
  plan_cdbm_ = rsl_.config().expected_rsl_cdbm;
  reference_measured_ = false;
  derived_ = derive();
  has_last_good_ = nv_.load(last_good_);
  StepDetector::Config step{};
  step.update_hz = config.rsl_update_hz;
  step.agc_tau_ms = config.agc_tau_ms;
  step.min_drop_cdb = rsl_.config().alarm_margin_cdb;
  step.max_fade_rate_cdb_per_s = std::clamp<int32_t>(config.max_fade_rate_cdb_per_s, 1, 100000);
  step.noise_cdb = reading_sigma_cdb();
  if (!step_detector_.configure(step)) return hal::Status::out_of_range;  // within check_config()'s ranges it takes them
  return hal::Status::ok;
}

namespace {

// ceil(sigma^2 / target^2), the readings a mean needs for an rms of target;
// at least 4 (a median-free mean of fewer is at the mercy of one outlier),
// at most 512 (8.5 min at 1 Hz: beyond that the link changes faster than the
// mean converges).
uint32_t samples_for(int64_t sigma_cdb, int64_t target_cdb) {
  const int64_t n = (sigma_cdb * sigma_cdb + target_cdb * target_cdb - 1) / (target_cdb * target_cdb);
  return static_cast<uint32_t>(std::clamp<int64_t>(n, 4, 512));
}

}  // namespace

AlignmentSupervisor::Derived AlignmentSupervisor::derive() const {
  Derived d{};
  const int64_t hpbw = config_.beamwidth_mdeg;
  // The noise the averages must beat: the online estimate, but never below
  // the quantisation's rms (res / sqrt 12 ~ res / 3.5, which averaging of a
  // noise-free reading does not reduce) nor 0.05 dB.
  const int64_t sigma = reading_sigma_cdb();
  // A first-order AGC settles to 5 % in 3 tau; the next fresh reading is up to one update later.
  d.settle_ms = 3 * config_.agc_tau_ms + (1000 + config_.rsl_update_hz - 1) / config_.rsl_update_hz;
  // Slope probe (verify after a slow drop): +-d, d = HPBW / 15, costs at most
  // 12 / 225 = 0.05 dB. Mispointing worth peaking loses 0.3 dB: theta_min =
  // HPBW sqrt(0.3 / 12) = 0.158 HPBW, slope 2 k theta_min = 379 473 / HPBW
  // [cdB/deg, HPBW in mdeg]. The slope ((R1 + R3) / 2 - R2) / 2d has the rms
  // 1.22 sigma_L / 2d; for 3 rms below the needed slope each level's mean
  // needs sigma_L <= 379 473 / HPBW x 2 HPBW / 15 000 / 3.67 = 13.8 cdB,
  // whatever the beamwidth.
  // A noisier reading than 0.3 dB gets a wider probe, up to 4 x (HPBW / 3.75,
  // 0.85 dB at the sides): the readings needed fall with its square, so a
  // 1.5 dB reading at a few Hz probes in seconds rather than minutes.
  const int64_t widen = std::clamp<int64_t>(sigma / 30, 1, 4);
  d.slope_probe_mdeg = static_cast<int32_t>(std::max<int64_t>(hpbw * widen / 15, 2));
  d.slope_needed_cdb_per_deg = static_cast<int32_t>(379473 / hpbw);
  d.slope_probe_samples = samples_for(sigma, 13 * widen);
  // Shape probe: the offset where the main beam loses shape_drop (1 dB, or two
  // resolution steps of a coarse reading): d = HPBW sqrt(drop / 12 dB). The
  // drop (centre mean - sides mean) has the rms sigma_L; sigma_L <= drop / 10
  // tells a main beam (drop ~ k d^2) from a flat floor (0) or a narrow
  // sidelobe (many dB) at 3 rms.
  d.shape_drop_cdb = std::max<int32_t>(100, 2 * config_.resolution_cdb);
  d.shape_probe_mdeg = static_cast<int32_t>(isqrt(static_cast<uint64_t>(hpbw * hpbw * d.shape_drop_cdb / 1200)));
  d.shape_probe_samples = samples_for(sigma, d.shape_drop_cdb / 10);
  // A peak round is judged on a mean good to 0.15 dB: its gain threshold,
  // 0.3 dB, is then 2 rms; finer costs a slow, noisy reading minutes a round
  // (1.5 dB at 5 Hz: 100 readings, 20 s, at 0.15 dB).
  d.level_samples = samples_for(sigma, 15);
  // Sweep speed: the known-curvature fit over a span of one HPBW with M
  // readings places the peak with an expected loss sigma^2 / (4 M) [dB];
  // for 0.02 dB, M >= sigma^2 / 800 [cdB^2], and at least 10 readings per
  // beamwidth for the fit's shape. The speed is then update_hz x HPBW / M.
  const int64_t per_hpbw = std::max<int64_t>(10, (sigma * sigma + 799) / 800);
  d.sweep_rate_mdeg_s = static_cast<int32_t>(std::min<int64_t>(config_.rsl_update_hz * hpbw / per_hpbw, 1000000));
  return d;
}

int32_t AlignmentSupervisor::reading_sigma_cdb() const {
  return std::max<int32_t>({noise_.rms_cdb(), config_.resolution_cdb * 2 / 7, 5});
}

int32_t AlignmentSupervisor::curvature_cdb_per_deg2() const {
  // Near the peak the loss is 12 (theta / HPBW)^2 dB: 1200 cdB / HPBW^2.
  const int64_t hpbw = config_.beamwidth_mdeg;
  return static_cast<int32_t>(int64_t{1200} * 1000000 / (hpbw * hpbw));
}

void AlignmentSupervisor::enter(AlignMode mode, const char* reason) {
  if (pending_reason_ == nullptr) pending_from_ = mode_;
  pending_reason_ = reason;
  mode_ = mode;
  mode_ticks_ = 0;
  derived_ = derive();  // the noise estimate as it is now, for this mode's dwells and sweeps
  if (mode == AlignMode::monitor) shape_rechecked_ = false;
  // Its history is of the mount still in monitor; its thresholds follow the
  // noise as estimated now (an estimate updated on every reading would count
  // the step it is to call as noise).
  step_detector_.restart();
  if (mode == AlignMode::monitor) step_detector_.set_noise(reading_sigma_cdb());
  stage_ = 0;
  step_ = Step::done;
}

bool AlignmentSupervisor::go(int32_t q1_mdeg, int32_t q2_mdeg, int32_t rate_mdeg_s) {
  const int32_t limit = config_.soft_limit_mdeg;
  const int32_t target[2] = {std::clamp(q1_mdeg, -limit, limit), std::clamp(q2_mdeg, -limit, limit)};
  step_ = Step::moving;
  step_ticks_ = 0;
  return motion_.move_to(target, rate_mdeg_s);
}

void AlignmentSupervisor::go_axis(int32_t q_mdeg, int32_t rate_mdeg_s) {
  if (axis_ == hal::Axis::q1) go(q_mdeg, motion_.angle_mdeg(hal::Axis::q2), rate_mdeg_s);
  else go(motion_.angle_mdeg(hal::Axis::q1), q_mdeg, rate_mdeg_s);
}

void AlignmentSupervisor::record_angles() {
  for (std::size_t a = 0; a < 2; ++a) angle_history_[a][history_next_] = motion_.angle_mdeg(static_cast<hal::Axis>(a));
  history_next_ = (history_next_ + 1) % kHistory;
}

int32_t AlignmentSupervisor::lagged_angle(hal::Axis axis) const {
  const std::size_t lag = ms_to_ticks(config_.rsl_lag_ms);
  const std::size_t slot = (history_next_ + kHistory - 1 - lag) % kHistory;
  return angle_history_[idx(axis)][slot];
}

void AlignmentSupervisor::note_best(int32_t cdbm, int32_t q1_mdeg, int32_t q2_mdeg) {
  if (cdbm <= best_cdbm_) return;
  best_cdbm_ = cdbm;
  best_q_mdeg_[0] = q1_mdeg;
  best_q_mdeg_[1] = q2_mdeg;
}

void AlignmentSupervisor::collect_samples(bool into_fit) {
  RslReading reading;
  while (rsl_.pop_reading(reading)) {
    noise_.add(reading, !motion_.moving());
    const bool consecutive = reading.seq == last_seq_ + 1;
    last_seq_ = reading.seq;
    if (reading.status != RslStatus::ok) {
      step_detector_.restart();
      continue;
    }
    if (mode_ == AlignMode::monitor) step_detector_.add(reading.cdbm, consecutive && !motion_.moving());
    const int32_t q1 = lagged_angle(hal::Axis::q1);
    const int32_t q2 = lagged_angle(hal::Axis::q2);
    if (mode_ == AlignMode::peak || mode_ == AlignMode::acquire) note_best(reading.cdbm, q1, q2);
    if (into_fit) add_to_fit(lagged_angle(axis_) - origin_mdeg_, reading.cdbm);
    const bool near_rejected = has_rejected_ && abs32(q1 - rejected_q_mdeg_[0]) < config_.beamwidth_mdeg &&
                               abs32(q2 - rejected_q_mdeg_[1]) < config_.beamwidth_mdeg;
    if (mode_ == AlignMode::acquire && acquire_stage_ == AcquireStage::sweeping && !detected_ && !near_rejected &&
        reading.cdbm >= rsl_.config().expected_rsl_cdbm - config_.detect_margin_cdb) {
      detected_ = true;
      detect_q_mdeg_[0] = q1;
      detect_q_mdeg_[1] = q2;
    }
  }
}

void AlignmentSupervisor::add_to_fit(int32_t x_mdeg, int32_t cdbm) {
  // The parabola holds in the main beam only: readings far below the best of
  // the sweep (towards a null, on a sidelobe) would bend the fit, so they are
  // left out, and a fit that began down there starts again.
  if (cdbm > sweep_best_cdbm_) {
    sweep_best_cdbm_ = cdbm;
    sweep_best_x_mdeg_ = x_mdeg;
  }
  const int32_t floor_cdbm = sweep_best_cdbm_ - kFitDepthCdb;
  if (cdbm < floor_cdbm) return;
  if (fit_lowest_cdbm_ < floor_cdbm) {
    fit_.reset(curvature_cdb_per_deg2());
    fit_lowest_cdbm_ = cdbm;
  }
  fit_lowest_cdbm_ = std::min(fit_lowest_cdbm_, cdbm);
  fit_.add(x_mdeg, cdbm);
}

bool AlignmentSupervisor::probe_step(int32_t& average_cdbm, uint32_t samples) {
  ++step_ticks_;
  switch (step_) {
    case Step::moving:
      // Settling into its window (within 0.01 deg) is as good as there: the
      // dwell's own settle time covers the rest.
      if (!motion_.moving() || motion_.settling()) {
        step_ = Step::settling;
        step_ticks_ = 0;
      }
      return false;
    case Step::settling:
      if (step_ticks_ >= ms_to_ticks(derived_.settle_ms)) {
        rsl_.start_average();
        step_ = Step::averaging;
        step_ticks_ = 0;
      }
      return false;
    case Step::averaging:
      if (rsl_.average_count() < samples) return false;
      average_cdbm = rsl_.average_cdbm();
      step_ = Step::done;
      return true;
    case Step::done:
      return true;
  }
  return false;
}

bool AlignmentSupervisor::update(Event& event) {
  if (!configured_) return false;
  ++ticks_;
  mode_ticks_ = sat_inc(mode_ticks_);  // saturates: after 497 days in one mode its timers stay expired
  record_angles();
  const int32_t expected = rsl_.config().expected_rsl_cdbm;
  if (rsl_.valid() && rsl_.filtered_cdbm() >= expected - 100) near_expected_tick_ = ticks_;
  record_level(rsl_.filtered_cdbm());
  if (rsl_.latest_cdbm() >= link_up_threshold_cdbm_ + kLinkUpGuardCdb) link_up_tick_ = ticks_;
  if (motion_.fault() && mode_ != AlignMode::fault) enter(AlignMode::fault, "motion layer in fault: no automatic alignment");

  switch (mode_) {
    case AlignMode::monitor: update_monitor(); break;
    case AlignMode::verify: update_verify(); break;
    case AlignMode::peak: update_peak(); break;
    case AlignMode::acquire: update_acquire(); break;
    case AlignMode::parked: update_parked(); break;
    case AlignMode::fault:
      collect_samples(false);
      if (!motion_.fault()) enter(AlignMode::monitor, "motion layer recovered");
      break;
    case AlignMode::hold:
    case AlignMode::manual: collect_samples(false); break;
  }
  if (pending_reason_ == nullptr) return false;
  event = {pending_from_, mode_, pending_reason_};
  pending_reason_ = nullptr;
  return true;
}

void AlignmentSupervisor::update_monitor() {
  collect_samples(false);
  if (!rsl_.valid()) return;
  const int32_t filtered = rsl_.filtered_cdbm();
  // A link at plan for a while with nothing stored (first start): this is the
  // commissioned position, the centre of any later search.
  if (!has_last_good_ && !motion_.moving() && ticks_ - near_expected_tick_ == 0 &&
      mode_ticks_ >= config_.tick_hz * kCommissionS) {
    save_last_good();
  }
  // A step the fast path called starts the alignment without the alarm's hold.
  const bool fast = fast_step_detected();
  const bool sudden = step_detected() || fast;
  ratchet_reference();
  if (!rsl_.alarm()) {
    beyond_mount_ = false;
    futile_tries_ = 0;  // the link is back: the next drop is news
  }
  if (fade_) {
    if (!rsl_.alarm()) fade_ = false;  // the level is back: the fade is over
    // During a fade only a sudden further drop, or the periodic re-check
    // (a slow drift hides as a fade), is looked at again.
    const bool recheck = mode_ticks_ >= backed_off_ticks(config_.fade_recheck_s);
    if (!fast && !(rsl_.alarm() && (sudden || recheck))) return;
  } else if (!rsl_.alarm() && !fast) {
    return;
  }
  // Far below the reference just after a start (a power loss mid-move), or
  // after a sudden deep drop: the beam may be lost, or a deep fade came.
  // Only the beam's shape where the mount points tells; no search before it.
  const bool just_started = level_count_ < kLevels;
  const bool deep = rsl_.drop_cdb() > config_.in_lobe_drop_cdb;
  sudden_start_ = sudden;
  started_far_below_ = just_started && deep;
  trigger_level_cdbm_ = filtered;
  if (deep && (just_started || sudden)) {
    ++alignments_;
    begin_verify(VerifyFor::deep_drop, just_started ? "started far below the reference: probing the beam's shape"
                                                    : "sudden deep drop: probing the beam's shape");
    return;
  }
  // A level still falling (rain building) would make the probe's readings
  // differ in time as well as in angle: wait until it settles.
  if (!sudden && level_ago(2000) - filtered > kSettledFallCdb) return;
  ++alignments_;
  if (!sudden) {
    begin_verify(VerifyFor::slow_drop, "slow sustained drop: probing for mispointing");
  } else {
    begin_peak();
    pending_reason_ = "sudden drop: the mount moved, peaking";
  }
}

void AlignmentSupervisor::ratchet_reference() {
  // Mispointing only ever lowers the level: a link steadily above the
  // reference means the reference is low (a plan below the real link, a
  // reading with a positive offset, a peak measured in rain). Over windows of
  // 5 s with the mount still, the mean level against the reference: above it
  // by 3 rms of that mean (sigma / sqrt(readings), at least 0.5 dB), the mean
  // becomes the reference.
  if (motion_.moving() || rsl_.alarm()) {
    above_reference_ticks_ = 0;
    return;
  }
  if (above_reference_ticks_ == 0) {
    above_reference_sum_cdbm_ = 0;
    above_reference_first_sample_ = rsl_.sample_count();
  }
  above_reference_sum_cdbm_ += rsl_.filtered_cdbm();
  if (++above_reference_ticks_ < 5 * config_.tick_hz) return;
  const int64_t mean = above_reference_sum_cdbm_ / above_reference_ticks_;
  const int64_t readings = std::max<int64_t>(1, rsl_.sample_count() - above_reference_first_sample_);
  const int64_t margin = std::max<int64_t>(50, 3 * noise_.rms_cdb() / static_cast<int64_t>(std::max<uint64_t>(isqrt(static_cast<uint64_t>(readings)), 1)));
  above_reference_ticks_ = 0;
  if (mean > rsl_.config().expected_rsl_cdbm + margin && rsl_.set_expected(static_cast<int32_t>(mean)) == hal::Status::ok) {
    reference_measured_ = true;
  } else if (mean >= rsl_.config().expected_rsl_cdbm - margin) {
    reference_measured_ = true;  // the link sits at the reference: it is confirmed
  }
}

void AlignmentSupervisor::record_level(int32_t filtered_cdbm) {
  if (ticks_ % kLevelEveryTicks != 0) return;
  levels_[level_next_] = filtered_cdbm;
  level_next_ = (level_next_ + 1) % kLevels;
  if (level_count_ < kLevels) ++level_count_;
}

int32_t AlignmentSupervisor::level_ago(uint32_t ms) const {
  const std::size_t back = std::min<std::size_t>(ms * config_.tick_hz / 1000 / kLevelEveryTicks + 1, level_count_);
  return levels_[(level_next_ + kLevels - back) % kLevels];
}

int32_t AlignmentSupervisor::level_mean_around(uint32_t centre_ms) const {
  // kMeanLevels levels, kLevelEveryTicks apart, centred on centre_ms ago.
  const uint32_t every_ms = level_every_ms();
  const uint32_t oldest_ms = centre_ms + every_ms * (kMeanLevels / 2);
  int64_t sum = 0;
  for (uint32_t i = 0; i < kMeanLevels; ++i) sum += level_ago(oldest_ms - i * every_ms);
  return static_cast<int32_t>(sum / kMeanLevels);
}

bool AlignmentSupervisor::fast_step_detected() const {
  const StepDetector::Verdict& v = step_detector_.verdict();
  if (!v.step) return false;
  // The filtered level before the fall: a level period older than the fall
  // (the filter trails it). Now it must be the alarm margin below that, and
  // have come down to the step's level within half the margin: a deep drop
  // is judged deep (probed before any search) on the level it fell to.
  const int32_t before = level_ago(v.ago_ms + level_every_ms());
  const int32_t margin = rsl_.config().alarm_margin_cdb;
  return rsl_.filtered_cdbm() <= before - std::max(margin, v.drop_cdb - margin / 2);
}

bool AlignmentSupervisor::step_detected() const {
  // A slip: the level fell by the margin within sudden_drop_ms, more than its
  // trend before (rain building) explains, and has stayed on that trend for
  // the alarm's hold time. The end of a rain ramp is a bend, not a step, and
  // an accelerating fade falls faster after than before.
  const uint32_t hold_ms = rsl_.config().hold_ms;
  if (level_count_ < kLevels || hold_ms < 1000) return false;
  // Each level is a mean over 0.5 s: a trend from two single filtered levels
  // is noisy enough (0.1 dB/s at 0.3 dB rms) to hide a 2 dB slip once
  // extrapolated. The windows by their centres, in ms ago: the slip came at
  // least hold_ms and at most hold_ms + sudden_drop_ms ago.
  const uint32_t now_ms = kMeanHalfMs;
  const uint32_t after_ms = hold_ms - 400 - kMeanHalfMs;  // from 0.4 s after the latest possible slip: settled
  const uint32_t before_ms = hold_ms + config_.sudden_drop_ms + kMeanHalfMs + 100;  // ends before the earliest
  const uint32_t earlier_ms = before_ms + 1000;
  const int64_t earlier = level_mean_around(earlier_ms);
  const int64_t before = level_mean_around(before_ms);
  const int64_t after = level_mean_around(after_ms);
  const int64_t now = level_mean_around(now_ms);
  const int64_t span_before_ms = earlier_ms - before_ms;  // the trend
  const int64_t span_step_ms = before_ms - after_ms;      // the step
  const int64_t span_after_ms = after_ms - now_ms;        // it stayed
  const int64_t margin = rsl_.config().alarm_margin_cdb;
  // The fall per span_before_ms, 1 s (> 0: falling); within the noise of two
  // means (3 sigma: 0.2 dB) it counts as none, so extrapolating it adds no noise.
  const int64_t raw_trend = earlier - before;
  const int64_t trend = raw_trend < kTrendDeadbandCdb && raw_trend > -kTrendDeadbandCdb ? 0 : raw_trend;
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
  for (uint32_t newer_ms = after_ms + kMeanHalfMs; newer_ms + config_.sudden_drop_ms <= before_ms; newer_ms += level_every_ms()) {
    sudden_fall = std::max<int64_t>(sudden_fall, int64_t{level_ago(newer_ms + config_.sudden_drop_ms)} - level_ago(newer_ms));
  }
  sudden_fall -= trend * config_.sudden_drop_ms / span_before_ms;
  return step >= margin && sudden_fall >= margin && stayed <= slack && stayed >= -slack && before - now >= margin;
}

void AlignmentSupervisor::begin_verify(VerifyFor why, const char* reason) {
  enter(AlignMode::verify, reason);
  verify_for_ = why;
  probe_stage_ = ProbeStage::start;
  second_pass_ = false;
}

void AlignmentSupervisor::update_verify() {
  collect_samples(false);
  if (verify_for_ == VerifyFor::slow_drop) update_slope_probe();
  else update_shape_probe();
}

void AlignmentSupervisor::update_slope_probe() {
  // Per axis three averaged readings at +d, -d, +d, then back:
  // ((R1 + R3) / 2 - R2) / 2d is the slope with a level that changes steadily
  // in time (rain building) cancelled.
  const int32_t probe = derived_.slope_probe_mdeg;
  const uint32_t samples = derived_.slope_probe_samples;
  int32_t average = 0;
  switch (probe_stage_) {
    case ProbeStage::start:
      axis_ = second_pass_ ? other(axis_) : motion_.connected_axis();
      origin_mdeg_ = motion_.angle_mdeg(axis_);
      if (!second_pass_) round_start_cdbm_ = rsl_.filtered_cdbm();
      go_axis(origin_mdeg_ + probe);
      probe_stage_ = ProbeStage::plus;
      break;
    case ProbeStage::plus:
      if (!probe_step(average, samples)) return;
      probe_plus_cdbm_ = average;
      go_axis(origin_mdeg_ - probe);
      probe_stage_ = ProbeStage::minus;
      break;
    case ProbeStage::minus:
      if (!probe_step(average, samples)) return;
      probe_minus_cdbm_ = average;
      go_axis(origin_mdeg_ + probe);
      probe_stage_ = ProbeStage::plus_again;
      break;
    case ProbeStage::plus_again:
      if (!probe_step(average, samples)) return;
      slope_cdb_per_deg_[idx(axis_)] = static_cast<int32_t>(
          (int64_t{probe_plus_cdbm_} + average - 2 * int64_t{probe_minus_cdbm_}) * 1000 / (4 * int64_t{probe}));
      sweep_direction_[idx(axis_)] = slope_cdb_per_deg_[idx(axis_)] < 0 ? -1 : 1;
      go_axis(origin_mdeg_);
      probe_stage_ = ProbeStage::judge;
      break;
    case ProbeStage::judge: {
      if (motion_.moving()) return;
      const int64_t g0 = slope_cdb_per_deg_[0];
      const int64_t g1 = second_pass_ ? slope_cdb_per_deg_[1] : 0;
      const auto slope = static_cast<int32_t>(isqrt(static_cast<uint64_t>(g0 * g0 + g1 * g1)));
      const bool level_moved = abs32(rsl_.filtered_cdbm() - round_start_cdbm_) > 2 * kSettledFallCdb;
      if (level_moved) {
        enter(AlignMode::monitor, "the level moved during the probe: looking again once it settles");
      } else if (slope >= derived_.slope_needed_cdb_per_deg) {
        begin_peak();
        pending_reason_ = "probe slope shows mispointing: peaking";
      } else if (!second_pass_) {
        second_pass_ = true;  // the other axis
        probe_stage_ = ProbeStage::start;
      } else {
        conclude_on_peak(round_start_cdbm_, true, "both sides alike: on the peak, the reference measured",
                         "both sides alike: a fade, not chasing it", "both sides alike: on our peak, the loss lies beyond this mount");
      }
      break;
    }
    default:
      break;
  }
}

void AlignmentSupervisor::update_shape_probe() {
  // Per axis six averaged readings at 0, +d, -d, +2d, -2d, 0, each mean's
  // time known, so the drift of the level over the probe (the two centre
  // readings) is taken out of every comparison. On the main beam the sides
  // drop k d^2 and k (2d)^2: shape_drop and four times it. A flat floor drops
  // neither; a sidelobe or a scatter ripple (lobes about lambda / D apart, a
  // little under one HPBW) drops at d but not four times as much at 2d. The
  // +-d pair alone already rules out a floor or a narrow lobe: then the probe
  // ends there, without going out to 2d (off the beam, that may be a null).
  static constexpr int32_t kOffsets[6] = {0, 1, -1, 2, -2, 0};  // in units of d
  static constexpr ProbeStage kNext[6] = {ProbeStage::plus,     ProbeStage::minus, ProbeStage::plus_far,
                                          ProbeStage::minus_far, ProbeStage::back,  ProbeStage::judge};
  const int32_t probe = derived_.shape_probe_mdeg;
  const uint32_t samples = derived_.shape_probe_samples;
  int32_t average = 0;
  if (probe_stage_ == ProbeStage::start) {
    axis_ = second_pass_ ? other(axis_) : motion_.connected_axis();
    origin_mdeg_ = motion_.angle_mdeg(axis_);
    step_ = Step::settling;  // the first mean where the mount is
    step_ticks_ = 0;
    probe_stage_ = ProbeStage::centre;
    return;
  }
  if (probe_stage_ != ProbeStage::judge) {
    if (!probe_step(average, samples)) return;
    const std::size_t i = probe_stage_ == ProbeStage::centre     ? 0
                          : probe_stage_ == ProbeStage::plus      ? 1
                          : probe_stage_ == ProbeStage::minus     ? 2
                          : probe_stage_ == ProbeStage::plus_far  ? 3
                          : probe_stage_ == ProbeStage::minus_far ? 4
                                                                  : 5;
    probe_levels_cdbm_[i] = average;
    probe_stage_ = kNext[i];
    if (i == 2 && near_drop_rules_out_main_beam()) {
      go_axis(origin_mdeg_);
      probe_stage_ = ProbeStage::judge;
      probe_cut_short_ = true;
      return;
    }
    if (i < 5) go_axis(origin_mdeg_ + kOffsets[i + 1] * probe);
    return;
  }
  if (probe_cut_short_ && motion_.moving()) return;  // back at the centre first
  const Shape shape = probe_cut_short_ ? Shape::not_main_beam : judge_shape();
  probe_cut_short_ = false;
  switch (shape) {
    case Shape::level_moved:
      enter(AlignMode::monitor, "the level moved during the probe: looking again once it settles");
      break;
    case Shape::not_main_beam:
      if (!sudden_start_ && !started_far_below_ && !searching_) {
        // A slow drop is a fade or a drift; a drift never left the main beam
        // unnoticed (the alarm is 0.8 dB). No blind search on a slow drop.
        conclude_on_peak(rsl_.filtered_cdbm(), false, "probe: no main-beam shape, the drop came slowly",
                         "probe: no main-beam shape, but the drop came slowly: a fade, no blind search",
                         "probe: no main-beam shape, but the drop came slowly: a fade, no blind search");
        break;
      }
      begin_acquire(searching_);
      pending_reason_ = verify_for_ == VerifyFor::peak_end ? "probe: a sidelobe, not the main beam: searching"
                                                           : "probe: not on the main beam: searching";
      break;
    case Shape::mispointed:
      if (verify_for_ == VerifyFor::peak_end) shape_rechecked_ = true;
      sweep_direction_[idx(axis_)] = probe_levels_cdbm_[3] >= probe_levels_cdbm_[4] ? 1 : -1;
      begin_peak();
      pending_reason_ = "probe: on the main beam, mispointed: peaking";
      break;
    case Shape::on_peak:
      if (!second_pass_) {
        second_pass_ = true;
        probe_stage_ = ProbeStage::start;
        break;
      }
      conclude_on_peak((probe_levels_cdbm_[0] + probe_levels_cdbm_[5]) / 2, true,
                       "probe: on the main beam's peak, the reference measured",
                       "probe: on the main beam's peak: a fade, not chasing it",
                       "probe: on our own peak after a sudden drop: the loss lies beyond this mount (far end?)");
      break;
  }
}

bool AlignmentSupervisor::near_drop_rules_out_main_beam() const {
  // Centre at t0, sides at t1 and t2: a level falling fast would bias this
  // half-probe, so it only ever rules out (wide bands), never rules in.
  const int32_t* r = probe_levels_cdbm_;
  const int64_t near_drop = int64_t{r[0]} - (int64_t{r[1]} + r[2]) / 2;
  const int64_t expected = derived_.shape_drop_cdb;
  return near_drop < -expected || near_drop > 4 * expected;
}

AlignmentSupervisor::Shape AlignmentSupervisor::judge_shape() const {
  // Dwell i at time i (0 .. 5): the centre's mean at 2.5, the +-d pair's at
  // 1.5, the +-2d pair's at 3.5; with the drift tau per dwell from the two
  // centre readings, each drop is corrected by its pair's time offset.
  const int32_t* r = probe_levels_cdbm_;
  const int64_t expected = derived_.shape_drop_cdb;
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
                        (10 * int64_t{derived_.shape_probe_mdeg});
  const int64_t needed = derived_.slope_needed_cdb_per_deg;
  return slope >= needed || slope <= -needed ? Shape::mispointed : Shape::on_peak;
}

void AlignmentSupervisor::begin_peak() {
  enter(AlignMode::peak, "peaking");
  peak_round_ = 0;
  second_axis_ = false;
  axis_sweeps_ = 0;
  peak_beyond_[0] = peak_beyond_[1] = false;
  axis_ = motion_.connected_axis();
  round_start_cdbm_ = rsl_.filtered_cdbm();
  fitted_peak_cdbm_ = -20000;
  best_cdbm_ = -20000;
}

void AlignmentSupervisor::begin_sweep(hal::Axis axis, int32_t from_mdeg, int32_t to_mdeg) {
  axis_ = axis;
  origin_mdeg_ = from_mdeg;
  fit_.reset(curvature_cdb_per_deg2());
  fit_lowest_cdbm_ = sweep_best_cdbm_ = -20000;
  sweep_best_x_mdeg_ = 0;
  // Slow enough for the fit's readings: per beamwidth (derived_), and at
  // least kSweepReadings over this sweep, whatever its width.
  const int64_t span_mdeg = abs32(to_mdeg - from_mdeg);
  const int64_t per_sweep = std::max<int64_t>(1, int64_t{config_.rsl_update_hz} * span_mdeg / kSweepReadings);
  go_axis(to_mdeg, static_cast<int32_t>(std::min<int64_t>(derived_.sweep_rate_mdeg_s, per_sweep)));
}

int32_t AlignmentSupervisor::offset_for_drop_mdeg(int32_t drop_cdb) const {
  // Near the beam drop = k theta^2: theta = 1000 sqrt(drop / k) mdeg.
  if (drop_cdb <= 0) return 0;
  const uint64_t theta2_mdeg2 = static_cast<uint64_t>(drop_cdb) * 1000000u / static_cast<uint64_t>(curvature_cdb_per_deg2());
  return static_cast<int32_t>(isqrt(theta2_mdeg2));
}

AlignmentSupervisor::SweepTrend AlignmentSupervisor::sweep_trend() {
  const int32_t level = rsl_.filtered_cdbm();
  // The filtered level trails the beam by the sensor lag and the filter:
  // until then it still tells how the last move ended, not this sweep.
  // (The supervisor runs once per reading, so the window is that many ticks.)
  // The filter spans window_samples readings: that many update periods.
  const uint32_t filter_ticks = rsl_.config().window_samples * config_.tick_hz / config_.rsl_update_hz;
  if (++sweep_ticks_ <= ms_to_ticks(config_.rsl_lag_ms) + filter_ticks) {
    sweep_start_cdbm_ = sweep_max_cdbm_ = level;
    return SweepTrend::undecided;
  }
  sweep_max_cdbm_ = std::max(sweep_max_cdbm_, level);
  const bool rose = sweep_max_cdbm_ >= sweep_start_cdbm_ + kRiseCdb;
  if (level >= (rose ? sweep_max_cdbm_ : sweep_start_cdbm_) - kFallCdb) return SweepTrend::undecided;
  return rose ? SweepTrend::past_peak : SweepTrend::downhill;
}

void AlignmentSupervisor::update_peak() {
  const int32_t width = sweep_width_mdeg_;
  int32_t average = 0;
  switch (stage_) {
    case 0: {  // to the near end of a sweep centred where the axis is
      collect_samples(false);
      sweep_center_mdeg_ = motion_.angle_mdeg(axis_);
      if (peak_round_ == 0 || peak_beyond_[idx(axis_)]) {
        // First round, or the peak lay beyond the last sweep's reach: sweep on
        // from where the axis is, at once, no further than the drop allows the
        // peak to be; the known curvature places it even behind the start.
        const int32_t drop = rsl_.config().expected_rsl_cdbm - rsl_.filtered_cdbm();
        if (peak_round_ == 0 && !peak_beyond_[idx(axis_)] && drop < kNothingToGainCdb) {
          stage_ = 3;  // this axis is on the beam already: a sweep would only take it off
          return;
        }
        sweep_width_mdeg_ = std::clamp(offset_for_drop_mdeg(drop) + kSweepMarginMdeg, kMinSweepMdeg, config_.peak_sweep_mdeg);
        sweep_center_mdeg_ += sweep_direction_[idx(axis_)] * sweep_width_mdeg_ / 2;
        stage_ = 1;
        return;
      }
      // Later rounds refine with a quarter of the sweep, centred, so they
      // never take a nearly aligned beam far off again.
      sweep_width_mdeg_ = config_.peak_sweep_mdeg / 4;
      go_axis(sweep_center_mdeg_ - sweep_direction_[idx(axis_)] * sweep_width_mdeg_ / 2);
      stage_ = 1;
      break;
    }
    case 1:  // there: sweep through, sampling
      collect_samples(false);
      if (motion_.moving() && !motion_.settling()) return;
      begin_sweep(axis_, motion_.angle_mdeg(axis_), sweep_center_mdeg_ + sweep_direction_[idx(axis_)] * width / 2);
      // A first sweep heads where the last one went: a sudden drop tells no direction.
      may_reverse_ = peak_round_ == 0 && axis_sweeps_ == 0;
      sweep_ticks_ = 0;
      ++axis_sweeps_;
      stage_ = 2;
      break;
    case 2: {  // fit; go to the peak, but no further than half a sweep beyond it
      collect_samples(true);
      if (motion_.moving() && !motion_.settling()) {
        const SweepTrend trend = sweep_trend();
        if (trend == SweepTrend::downhill && may_reverse_) {
          // Falling from the start without ever rising: the peak is behind.
          // The sweep turns and covers the other side from the start.
          motion_.stop_motion();
          may_reverse_ = false;
          sweep_direction_[idx(axis_)] = -sweep_direction_[idx(axis_)];
          sweep_center_mdeg_ = origin_mdeg_ + sweep_direction_[idx(axis_)] * width / 2;
          stage_ = 1;
        } else if (trend != SweepTrend::undecided) {
          motion_.stop_motion();  // past the peak: the rest of the sweep would only go downhill
        }
        return;
      }
      const PeakEstimate e = fit_.estimate(width / 3);
      // Without a fit, to the best reading; on, if that was where the sweep ended.
      int32_t target = origin_mdeg_ + sweep_best_x_mdeg_;
      peak_beyond_[idx(axis_)] = abs32(target - motion_.angle_mdeg(axis_)) < width / 8;
      if (e.valid) {
        const int32_t reach = width;  // from the centre: the sweep's half width plus as much again
        const int32_t fitted = origin_mdeg_ + e.peak_mdeg;
        target = std::clamp(fitted, sweep_center_mdeg_ - reach, sweep_center_mdeg_ + reach);
        peak_beyond_[idx(axis_)] = target != fitted;
        fitted_peak_cdbm_ = std::max(fitted_peak_cdbm_, e.peak_cdbm);
        // The next sweep of this axis heads towards the side the peak was found on.
        sweep_direction_[idx(axis_)] = target >= motion_.angle_mdeg(axis_) ? 1 : -1;
      }
      go_axis(target);
      stage_ = 3;
      break;
    }
    case 3:  // at this axis's peak: on along this axis, the other axis, or judge the round
      collect_samples(false);
      if (motion_.moving()) return;
      if (peak_beyond_[idx(axis_)] && axis_sweeps_ < kMaxAxisSweeps) {
        // The peak lies beyond this sweep's reach: on along this axis
        // before the relay switches; the other axis cannot help it.
        stage_ = 0;
        return;
      }
      axis_sweeps_ = 0;
      if (!second_axis_) {
        second_axis_ = true;
        axis_ = other(axis_);
        stage_ = 0;
        return;
      }
      second_axis_ = false;
      step_ = Step::settling;
      step_ticks_ = 0;
      stage_ = 4;
      break;
    case 4: {
      collect_samples(false);
      if (!probe_step(average, derived_.level_samples)) return;
      const int32_t expected = rsl_.config().expected_rsl_cdbm;
      const bool improved = average > round_start_cdbm_ + 30;
      const bool main_beam = average >= expected - config_.accept_margin_cdb;
      // Within 0.3 dB of the fitted peak (or of plan): nothing left to gain.
      // The fitted peak counts only when both fits bracketed their peak.
      const bool bracketed = !peak_beyond_[0] && !peak_beyond_[1] && peak_round_ >= 1;
      const bool at_peak = average >= expected - 30 || (bracketed && average >= fitted_peak_cdbm_ - 30);
      ++peak_round_;
      const bool worse = average < round_start_cdbm_ - kRiseCdb;
      if (worse && peak_round_ < config_.max_peak_rounds && best_cdbm_ > average + kRiseCdb) {
        // The round lost level (noise led a fit astray): back to where the best
        // reading was, and peak again from there. A peak never ends below its start.
        go(best_q_mdeg_[0], best_q_mdeg_[1]);
        round_start_cdbm_ = best_cdbm_ - kFallCdb;  // the best was one reading: judge the next round against less
        axis_ = motion_.connected_axis();
        second_axis_ = false;
        stage_ = 5;
        break;
      }
      if (main_beam && (!improved || at_peak || peak_round_ >= config_.max_peak_rounds)) {
        if (average >= expected - rsl_.config().alarm_margin_cdb) {
          // Back at the reference, or a real gain: the reference is what the
          // peak measures (the plan only seeds it), so an offset or slope
          // error of the reading hides nothing.
          if (rsl_.set_expected(average) == hal::Status::ok) reference_measured_ = true;
          finish_alignment("aligned on the main beam");
        } else {
          conclude_on_peak(average, false, "aligned on the main beam", "on our peak, below the reference: a fade",
                           "on our peak after a sudden drop, below the reference: the loss lies beyond this mount");
        }
      } else if ((peak_round_ >= config_.max_peak_rounds || (!improved && !main_beam)) && !shape_rechecked_) {
        // Far below the reference: a fade on the peak, or not the main beam.
        // Only the beam's shape tells; a search happens only if it is not there.
        has_rejected_ = true;
        rejected_q_mdeg_[0] = detect_q_mdeg_[0];
        rejected_q_mdeg_[1] = detect_q_mdeg_[1];
        begin_verify(VerifyFor::peak_end, "peak far below the reference: probing the beam's shape");
      } else if (peak_round_ >= config_.max_peak_rounds || (!improved && !main_beam)) {
        // Probed once already, peaked again, and still nothing: a sidelobe.
        shape_rechecked_ = false;
        begin_acquire(searching_);
        pending_reason_ = "peak far below the reference: a sidelobe, searching";
      } else {
        round_start_cdbm_ = average;
        axis_ = motion_.connected_axis();
        second_axis_ = false;
        stage_ = 0;
      }
      break;
    }
    case 5:  // back at the best position of a round that lost level
      collect_samples(false);
      if (motion_.moving()) return;
      stage_ = 0;
      break;
    default:
      break;
  }
}

void AlignmentSupervisor::save_last_good() {
  const int32_t q[2] = {motion_.angle_mdeg(hal::Axis::q1), motion_.angle_mdeg(hal::Axis::q2)};
  if (nv_.save(q) == hal::Status::ok) {
    last_good_.q_mdeg[0] = q[0];
    last_good_.q_mdeg[1] = q[1];
    has_last_good_ = true;
  }
}

void AlignmentSupervisor::conclude_on_peak(int32_t level_cdbm, bool probed, const char* at_reference, const char* fade,
                                           const char* beyond_reason) {
  const int32_t reference = rsl_.config().expected_rsl_cdbm;
  // Commissioning takes a level below the plan only from a probe that showed
  // the mount on its peak; a peak round that merely gained nothing is no proof.
  const bool commissioning = probed && !reference_measured_ && level_cdbm >= plan_cdbm_ - config_.plan_tolerance_cdb;
  if (commissioning || level_cdbm >= reference - rsl_.config().alarm_margin_cdb) {
    if (rsl_.set_expected(level_cdbm) == hal::Status::ok) reference_measured_ = true;
    finish_alignment(at_reference);
    return;
  }
  // Beyond this mount only if the alignment gained nothing on a sudden drop:
  // a slip it corrected leaves, at most, a fade on top.
  const bool gained = level_cdbm >= trigger_level_cdbm_ + rsl_.config().alarm_margin_cdb;
  const bool beyond = sudden_start_ && !gained;
  const uint32_t tries = futile_tries_;
  finish_alignment(beyond ? beyond_reason : fade);
  fade_ = true;
  beyond_mount_ = beyond;
  futile_tries_ = sat_inc(tries);  // the same loss again: look again later, not sooner
}

hal::Status AlignmentSupervisor::set_reference(int32_t reference_cdbm) {
  const hal::Status status = rsl_.set_expected(reference_cdbm);
  if (status == hal::Status::ok) reference_measured_ = true;
  return status;
}

void AlignmentSupervisor::finish_alignment(const char* reason) {
  searching_ = false;
  futile_tries_ = 0;
  save_last_good();
  // Still below the alarm level (rain): only a further drop starts again.
  fade_ = rsl_.alarm();
  enter(AlignMode::monitor, reason);
}

void AlignmentSupervisor::begin_acquire(bool resume) {
  enter(AlignMode::acquire, "searching");
  acquire_stage_ = AcquireStage::next_row;
  other_end_pending_ = false;
  detected_ = false;
  searching_ = true;
  if (resume) return;  // the rows, the pass, the budget and the best go on
  for (std::size_t a = 0; a < 2; ++a) {
    center_mdeg_[a] = has_last_good_ ? last_good_.q_mdeg[a] : motion_.angle_mdeg(static_cast<hal::Axis>(a));
  }
  row_ = 0;
  search_pass_ = 0;
  search_legs_ = 0;
  // The receiver threshold in the reading's own terms: the reference less the
  // plan's clear-sky margin (an offset of the reading cancels).
  link_up_threshold_cdbm_ = rsl_.config().expected_rsl_cdbm - config_.fade_margin_cdb;
  link_up_search_ = config_.fade_margin_cdb > 0 && rsl_.filtered_cdbm() >= link_up_threshold_cdbm_ + kLinkUpGuardCdb;
  link_up_tick_ = ticks_;
  leg_cut_ = false;
  dead_rows_ = 0;
  has_rejected_ = false;
  acquire_start_tick_ = ticks_;
  best_cdbm_ = -20000;
}

uint32_t AlignmentSupervisor::link_down_for_ms() const {
  // The raw reading (the filter would add its delay to the outage) near the threshold.
  return ticks_ - link_up_tick_ > 0 ? (ticks_ - link_up_tick_) * 1000u / config_.tick_hz : 0u;
}

int32_t AlignmentSupervisor::row_rate_mdeg_s() const {
  // A row must see the main beam: three readings while it crosses one HPBW,
  // so at most f x HPBW / 3 (the fastest useful scan). With the link up, a
  // row's end may lie where it is down: no faster than the axis can brake
  // from within kLinkUpBrakeMs there.
  const int64_t seeing = int64_t{config_.rsl_update_hz} * config_.beamwidth_mdeg / 3;
  const int64_t braking = guarded() ? motion_.rate_to_stop_within_mdeg_s(hal::Axis::q1, kLinkUpBrakeMs) : seeing;
  return static_cast<int32_t>(std::clamp<int64_t>(std::min(seeing, braking), 1, 1000000));
}

void AlignmentSupervisor::update_acquire() {
  collect_samples(false);
  const int32_t limit = config_.soft_limit_mdeg;
  // Two passes: first the near field (most slips are a few degrees), then
  // the whole search radius.
  const int32_t radius = search_pass_ == 0 ? std::min(config_.search_near_mdeg, config_.search_radius_mdeg)
                                           : config_.search_radius_mdeg;
  if (ticks_ - acquire_start_tick_ > config_.search_budget_s * config_.tick_hz) {
    motion_.stop_motion();
    futile_tries_ = sat_inc(futile_tries_);
    enter(AlignMode::parked, "search budget spent: parked at the best position found");
    return;
  }
  const int32_t low = std::max(center_mdeg_[0] - radius, -limit);
  const int32_t high = std::min(center_mdeg_[0] + radius, limit);
  switch (acquire_stage_) {
    case AcquireStage::next_row: {  // rows at 0, +h, -h, +2h, ... from the centre
      const int32_t ring = (row_ + 1) / 2;
      const int32_t offset = ring * config_.search_step_mdeg * (row_ % 2 == 1 ? 1 : -1);
      // Two guarded rows in a row whose start had the link down (a ring on
      // both sides): the region where the link stays up is covered, and the
      // beam is not in it. The whole radius follows, unguarded: finding the
      // beam is worth the outage its crossing costs.
      if (guarded() && dead_rows_ >= 2) {
        search_pass_ = 1;
        row_ = 0;
        return;
      }
      if (ring * config_.search_step_mdeg > radius) {
        if (search_pass_ == 0 && config_.search_near_mdeg < config_.search_radius_mdeg) {
          search_pass_ = 1;  // the near field is clear: the whole radius
          row_ = 0;
          return;
        }
        futile_tries_ = sat_inc(futile_tries_);
        enter(AlignMode::parked, "search area covered: parked at the best position found");
        return;
      }
      const int32_t el = center_mdeg_[1] + offset;
      ++row_;
      if (el > limit || el < -limit) return;  // outside the travel: next row
      // A search that began with the link up changes rows where the level was
      // best (the fast axis goes back first), not out at a row's end where
      // the link is down: the slow row change is where an outage would last.
      go(guarded() ? best_q_mdeg_[0] : motion_.angle_mdeg(hal::Axis::q1), el);
      acquire_stage_ = AcquireStage::to_row;
      break;
    }
    case AcquireStage::to_row: {  // on the row: sweep to its far end (both ends, from the middle)
      if (motion_.moving()) return;
      if (guarded()) {
        // The row change itself took the link down: not a row to sweep.
        if (step_ticks_++ < ms_to_ticks(derived_.settle_ms)) return;  // the reading catches up first
        step_ticks_ = 0;
        if (rsl_.latest_cdbm() < link_up_threshold_cdbm_ + kLinkUpGuardCdb) {
          ++dead_rows_;
          acquire_stage_ = AcquireStage::next_row;
          return;
        }
        dead_rows_ = 0;
      }
      const int32_t az = motion_.angle_mdeg(hal::Axis::q1);
      const bool far_is_low = az - low > high - az;
      go(guarded() ? (far_is_low ? high : low) : (far_is_low ? low : high), motion_.angle_mdeg(hal::Axis::q2),
         row_rate_mdeg_s());
      other_end_pending_ = guarded();
      ++search_legs_;
      acquire_stage_ = AcquireStage::sweeping;
      break;
    }
    case AcquireStage::sweeping:  // collect_samples() flags a detection
      if (detected_) {
        motion_.stop_motion();
        acquire_stage_ = AcquireStage::braking;
      } else if (guarded() && !leg_cut_ && motion_.moving() && !motion_.settling() &&
                 link_down_for_ms() > kLinkUpCrossingMs) {
        // The near field of a search that began with the link up crosses a
        // null (narrow: tens of ms at row speed) but turns back from a region
        // where the link stays down.
        motion_.stop_motion();
        leg_cut_ = true;
      } else if ((!motion_.moving() || motion_.settling()) && other_end_pending_) {
        // Reversed as soon as the row's end is reached: no dwell out there.
        other_end_pending_ = false;
        leg_cut_ = false;
        const int32_t az = motion_.angle_mdeg(hal::Axis::q1);
        go(az - low > high - az ? low : high, motion_.angle_mdeg(hal::Axis::q2), row_rate_mdeg_s());
        ++search_legs_;
      } else if (!motion_.moving()) {
        leg_cut_ = false;
        acquire_stage_ = AcquireStage::next_row;
      }
      break;
    case AcquireStage::braking:  // braked: back to where the beam was seen
      if (motion_.moving()) return;
      go(detect_q_mdeg_[0], detect_q_mdeg_[1]);
      acquire_stage_ = AcquireStage::to_detection;
      break;
    case AcquireStage::to_detection:
      if (motion_.moving()) return;
      begin_peak();
      pending_reason_ = "main beam found: peaking";
      break;
  }
}

uint32_t AlignmentSupervisor::backed_off_ticks(uint32_t base_s) const {
  // A loss this end cannot fix (a fade, a beam out of reach) is looked at
  // again after base_s, then twice, four times ... as long (at most 64 x or
  // a day): a futile probe or search does not repeat every few minutes, and
  // the relay's operations stay bounded (a probe costs two, a search dozens).
  const uint32_t doublings = std::min<uint32_t>(futile_tries_ > 0 ? futile_tries_ - 1 : 0, kMaxBackoffDoublings);
  const uint64_t seconds = std::min<uint64_t>(uint64_t{base_s} << doublings, 86400);
  return static_cast<uint32_t>(seconds * config_.tick_hz);
}

void AlignmentSupervisor::update_parked() {
  collect_samples(false);
  if (mode_ticks_ == 1) go(best_q_mdeg_[0], best_q_mdeg_[1]);
  if (rsl_.valid() && !rsl_.alarm()) {
    enter(AlignMode::monitor, "RSL back within the margin");
  } else if (mode_ticks_ >= backed_off_ticks(config_.retry_after_s)) {
    ++alignments_;
    begin_acquire();
    pending_reason_ = "retry after giving up";
  }
}

void AlignmentSupervisor::start_align() {
  if (mode_ == AlignMode::fault) return;
  ++alignments_;
  fade_ = false;
  if (rsl_.drop_cdb() > config_.in_lobe_drop_cdb) {
    begin_acquire();
    pending_reason_ = "operator: START_ALIGN, deep drop: searching";
  } else {
    begin_peak();
    pending_reason_ = "operator: START_ALIGN";
  }
}

void AlignmentSupervisor::hold() {
  if (mode_ == AlignMode::peak || mode_ == AlignMode::acquire || mode_ == AlignMode::verify) motion_.stop_motion();
  enter(AlignMode::hold, "operator: HOLD");
}

void AlignmentSupervisor::abort() {
  motion_.stop_motion();
  enter(AlignMode::hold, "operator: ABORT");
}

void AlignmentSupervisor::manual() {
  if (mode_ != AlignMode::manual) enter(AlignMode::manual, "operator moves the mount");
}

AlignmentSupervisor::Status AlignmentSupervisor::status() const {
  return {mode_, fade_, beyond_mount_, reference_measured_, best_cdbm_, {best_q_mdeg_[0], best_q_mdeg_[1]}, {last_good_.q_mdeg[0], last_good_.q_mdeg[1]},
          has_last_good_, alignments_, search_legs_};
}

}  // namespace aa::fw
