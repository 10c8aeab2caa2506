#include "aa/fw/align_context.hpp"

#include <algorithm>

#include "aa/fw/isqrt.hpp"

namespace aa::fw {

void LevelHistory::record(uint32_t tick, int32_t filtered_cdbm) {
  if (tick % kEveryTicks != 0) return;
  levels_[next_] = filtered_cdbm;
  next_ = (next_ + 1) % kLevels;
  if (count_ < kLevels) ++count_;
}

int32_t LevelHistory::ago(uint32_t ms) const {
  const std::size_t back = std::min<std::size_t>(ms * tick_hz_ / 1000 / kEveryTicks + 1, count_);
  return levels_[(next_ + kLevels - back) % kLevels];
}

int32_t LevelHistory::mean_around(uint32_t centre_ms) const {
  const uint32_t oldest_ms = centre_ms + every_ms() * (kMeanLevels / 2);
  int64_t sum = 0;
  for (uint32_t i = 0; i < kMeanLevels; ++i) sum += ago(oldest_ms - i * every_ms());
  return static_cast<int32_t>(sum / kMeanLevels);
}

bool Dwell::update(const MotionPort& motion, RslMonitor& rsl, uint32_t settle_ticks, uint32_t samples,
                   int32_t& average_cdbm) {
  ++ticks_;
  switch (phase_) {
    case Phase::moving:
      // Settling into its window (within 0.01 deg) is as good as there: the
      // dwell's own settle time covers the rest.
      if (!motion.moving() || motion.settling()) start(Phase::settling);
      return false;
    case Phase::settling:
      if (ticks_ >= settle_ticks) {
        rsl.start_average();
        start(Phase::averaging);
      }
      return false;
    case Phase::averaging:
      if (rsl.average_count() < samples) return false;
      average_cdbm = rsl.average_cdbm();
      bounded_ = rsl.average_bound_count() > 0;
      phase_ = Phase::done;
      return true;
    case Phase::done:
      return true;
  }
  return false;
}

void AlignContext::configure(const AlignConfig& c) {
  config = c;
  noise.reset(c.noise_cdb);
  levels.configure(c.tick_hz);
  plan_cdbm = rsl.config().expected_rsl_cdbm;
  reference_measured = false;
  derived = derive();
  has_last_good = nv.load(last_good);
  has_bearing = false;
}

void AlignContext::tick() {
  ++ticks;
  mode_ticks = sat_inc(mode_ticks);  // saturates: after 497 days in one mode its timers stay expired
  still_ticks = motion.moving() ? 0 : sat_inc(still_ticks);
  record_angles();
  if (rsl.valid() && rsl.filtered_cdbm() >= rsl.config().expected_rsl_cdbm - 100) near_expected_tick = ticks;
  levels.record(ticks, rsl.filtered_cdbm());
  if (rsl.latest_cdbm() >= link_up_threshold_cdbm + kLinkUpGuardCdb) link_up_tick = ticks;
}

void AlignContext::record_angles() {
  for (std::size_t a = 0; a < 2; ++a) {
    const int32_t angle = motion.angle_mdeg(static_cast<hal::Axis>(a));
    const int64_t step = int64_t{angle} - newest_mdeg_[a];
    if (step < INT16_MIN || step > INT16_MAX) {
      restart_history(a, angle);
    } else {
      angle_steps_[a][history_next_] = static_cast<int16_t>(step);
      newest_mdeg_[a] = angle;
    }
  }
  history_next_ = (history_next_ + 1) % kHistory;
  // The lagged entry moves on by one: by the step that entered it.
  const std::size_t lagged_slot = (history_next_ + kHistory - 1 - lagged_ticks_) % kHistory;
  for (std::size_t a = 0; a < 2; ++a) lagged_mdeg_[a] += angle_steps_[a][lagged_slot];
}

void AlignContext::restart_history(std::size_t axis, int32_t angle_mdeg) {
  angle_steps_[axis].fill(0);
  newest_mdeg_[axis] = angle_mdeg;
  lagged_mdeg_[axis] = angle_mdeg;
}

bool AlignContext::still_levels_over(uint32_t span_ms) const {
  return still_ticks >= ms_to_ticks(span_ms + config.rsl_lag_ms + filter_span_ms());
}

bool AlignContext::fell_faster_than_fades(int32_t& before_cdbm, int32_t& fall_cdb) const {
  // Against the level W = sudden_drop_ms + 3 AGC tau + the filter's span
  // earlier (the level before the fall began, as the filter saw it), a fall
  // by more than the fastest fade covers in W, R W, plus the alarm margin.
  // A filter longer than the level history (a slow or noisy reading) holds
  // the readings of that long: its medians over W' = sudden_drop_ms + 3 AGC
  // tau + two update periods (the median's own delay), by more than R W'
  // plus 6 rms of two medians' difference (a median of 3 is 1.16 sigma: 6 x
  // 1.16 x sqrt(2) sigma = 9.8 sigma): 15 dB at 1.5 dB, beside a 40 dB fall
  // onto the floor. A fade falls R W at most.
  uint32_t span_ms = fast_fall_window_ms();
  int32_t before = levels.ago(span_ms);
  int32_t now = rsl.filtered_cdbm();
  int32_t noise_cdb = rsl.config().alarm_margin_cdb;
  if (span_ms >= LevelHistory::kLevels * levels.every_ms()) {
    const uint32_t period_ms = (1000 + config.rsl_update_hz - 1) / config.rsl_update_hz;
    const uint32_t back = (config.sudden_drop_ms + 3 * config.agc_tau_ms + 3 * period_ms - 1) / period_ms;
    if (back >= rsl.median_count()) return false;
    span_ms = back * period_ms;
    before = rsl.median_ago(back);
    now = rsl.median_ago(0);
    noise_cdb = 98 * reading_sigma_cdb() / 10;
  }
  if (before - now <= int64_t{config.max_fade_rate_cdb_per_s} * span_ms / 1000 + noise_cdb) return false;
  before_cdbm = before;
  fall_cdb = before - now;
  return true;
}

uint32_t AlignContext::fast_fall_window_ms() const {
  return config.sudden_drop_ms + 3 * config.agc_tau_ms + filter_span_ms();
}

int32_t AlignContext::beam_level_cdbm() const {
  const int32_t reference = rsl.config().expected_rsl_cdbm;
  if (!has_fade_level) return reference;
  return std::clamp(fade_level_cdbm, reference - std::max<int32_t>(config.fade_margin_cdb, 0), reference);
}

AlignSample AlignContext::sample(const RslReading& reading) {
  // The floor's spread is the detector's, not the reading's noise.
  if (!reading.below_range) noise.add(reading, !motion.moving());
  AlignSample s{};
  s.ok = reading.status == RslStatus::ok;
  s.below_range = reading.below_range;
  s.consecutive = reading.seq == last_seq_ + 1;
  last_seq_ = reading.seq;
  s.cdbm = reading.cdbm;
  const std::size_t lag = std::min<std::size_t>(ms_to_ticks(config.rsl_lag_ms), kHistory - 1);
  if (lag != lagged_ticks_) {
    // A new lag (configure()): the entry that far back, from the newest.
    for (std::size_t a = 0; a < 2; ++a) {
      int32_t angle = newest_mdeg_[a];
      for (std::size_t k = 0; k < lag; ++k) angle -= angle_steps_[a][(history_next_ + kHistory - 1 - k) % kHistory];
      lagged_mdeg_[a] = angle;
    }
    lagged_ticks_ = lag;
  }
  s.q_mdeg[0] = lagged_mdeg_[0];
  s.q_mdeg[1] = lagged_mdeg_[1];
  return s;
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

AlignDerived AlignContext::derive() const {
  AlignDerived d{};
  const int64_t hpbw = config.beamwidth_mdeg;
  const int64_t sigma = reading_sigma_cdb();
  // A first-order AGC settles to 5 % in 3 tau; the next fresh reading is up to one update later.
  d.settle_ms = 3 * config.agc_tau_ms + (1000 + config.rsl_update_hz - 1) / config.rsl_update_hz;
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
  d.shape_drop_cdb = std::max<int32_t>(100, 2 * config.resolution_cdb);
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
  d.sweep_rate_mdeg_s = static_cast<int32_t>(std::min<int64_t>(config.rsl_update_hz * hpbw / per_hpbw, 1000000));
  return d;
}

int32_t AlignContext::reading_sigma_cdb() const {
  // The online estimate, but never below the quantisation's rms (res / sqrt 12
  // ~ res / 3.5, which averaging of a noise-free reading does not reduce) nor
  // 0.05 dB.
  return std::max<int32_t>({noise.rms_cdb(), config.resolution_cdb * 2 / 7, 5});
}

int32_t AlignContext::level_band_cdb() const {
  // 3 sqrt 2 = 4.24 ~ 17 / 4; sqrt(16 w) = 4 sqrt(w) keeps the root's precision.
  const int64_t window = std::max<uint32_t>(rsl.config().window_samples, 1);
  const int64_t band = int64_t{17} * reading_sigma_cdb() / static_cast<int64_t>(isqrt(static_cast<uint64_t>(16 * window)));
  return static_cast<int32_t>(std::clamp<int64_t>(band, kSettledFallCdb, 10000));
}

int32_t AlignContext::curvature_cdb_per_deg2() const {
  const int64_t hpbw = config.beamwidth_mdeg;
  return static_cast<int32_t>(int64_t{1200} * 1000000 / (hpbw * hpbw));
}

uint32_t AlignContext::backed_off_ticks(uint32_t base_s) const {
  // A loss this end cannot fix (a fade, a beam out of reach) is looked at
  // again after base_s, then twice, four times ... as long (at most 64 x or
  // a day): a futile probe or search does not repeat every few minutes, and
  // the relay's operations stay bounded (a probe costs two, a search dozens).
  const uint32_t doublings = std::min<uint32_t>(futile_tries > 0 ? futile_tries - 1 : 0, kMaxBackoffDoublings);
  const uint64_t seconds = std::min<uint64_t>(uint64_t{base_s} << doublings, 86400);
  return static_cast<uint32_t>(seconds * config.tick_hz);
}

bool AlignContext::go(int32_t q1_mdeg, int32_t q2_mdeg, int32_t rate_mdeg_s) {
  const int32_t limit = config.soft_limit_mdeg;
  const int32_t target[2] = {std::clamp(q1_mdeg, -limit, limit), std::clamp(q2_mdeg, -limit, limit)};
  return motion.move_to(target, rate_mdeg_s);
}

bool AlignContext::go_axis(hal::Axis axis, int32_t q_mdeg, int32_t rate_mdeg_s) {
  if (axis == hal::Axis::q1) return go(q_mdeg, motion.angle_mdeg(hal::Axis::q2), rate_mdeg_s);
  return go(motion.angle_mdeg(hal::Axis::q1), q_mdeg, rate_mdeg_s);
}

void AlignContext::note_best(int32_t cdbm, const int32_t (&q_mdeg)[2]) {
  if (cdbm <= best_cdbm) return;
  best_cdbm = cdbm;
  best_q_mdeg[0] = q_mdeg[0];
  best_q_mdeg[1] = q_mdeg[1];
}

void AlignContext::save_last_good() {
  const int32_t q[2] = {motion.angle_mdeg(hal::Axis::q1), motion.angle_mdeg(hal::Axis::q2)};
  if (nv.save(q) == hal::Status::ok) {
    last_good.q_mdeg[0] = q[0];
    last_good.q_mdeg[1] = q[1];
    has_last_good = true;
    has_bearing = false;  // aligned: the last good position centres the searches now
  }
}

uint32_t AlignContext::link_down_for_ms() const {
  // The raw reading (the filter would add its delay to the outage) near the threshold.
  return ticks - link_up_tick > 0 ? (ticks - link_up_tick) * 1000u / config.tick_hz : 0u;
}

}  // namespace aa::fw
