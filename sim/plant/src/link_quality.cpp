#include "aa/plant/link_quality.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace aa::plant {

namespace {

// Simulator steps are sums of doubles (1000 x 1 ms != 1 s exactly): a second
// (or a defect persistence) is complete when this close to its length.
constexpr double kTimeTolerance = 1e-9;  // [s]

double ratio(int64_t num, int64_t den) {
  return den > 0 ? static_cast<double>(num) / static_cast<double>(den) : 0.0;
}

int32_t saturate_i32(int64_t v) {
  return static_cast<int32_t>(std::clamp<int64_t>(v, std::numeric_limits<int32_t>::min(),
                                                  std::numeric_limits<int32_t>::max()));
}

// Linear Eb/N0 at which qpsk_ber() equals `ber` (0 < ber < 0.5): bisection on
// the decreasing curve, in dB so the bracket is wide and the steps even.
double ebn0_db_for_ber(double ber) {
  double lo_db = -30.0;  // BER ~ 0.46 here
  double hi_db = 30.0;   // BER ~ 1e-436 (underflows to 0)
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo_db + hi_db);
    if (BlockErrorModel::qpsk_ber(std::pow(10.0, mid / 10.0)) > ber) {
      lo_db = mid;
    } else {
      hi_db = mid;
    }
  }
  return 0.5 * (lo_db + hi_db);
}

}  // namespace

// ---------------------------------------------------------------- BlockErrorModel

BlockErrorModel::BlockErrorModel(const LinkQualityParams& params, uint64_t seed)
    : params_(params), rng_(seed) {
  if (!std::isfinite(params.rx_threshold_dbm) || !(params.threshold_ber > 0.0) ||
      !(params.threshold_ber < 0.5) || !(params.defect_margin_db >= 0.0) ||
      !std::isfinite(params.defect_margin_db) || params.bits_per_block <= 0 ||
      params.blocks_per_second <= 0) {
    throw std::invalid_argument("BlockErrorModel: params out of range");
  }
  threshold_ebn0_db_ = ebn0_db_for_ber(params.threshold_ber);
}

double BlockErrorModel::qpsk_ber(double ebn0_linear) {
  return 0.5 * std::erfc(std::sqrt(std::max(ebn0_linear, 0.0)));
}

double BlockErrorModel::ebn0_db(double rsl_dbm) const {
  return threshold_ebn0_db_ + (rsl_dbm - params_.rx_threshold_dbm);
}

double BlockErrorModel::ber(double rsl_dbm) const {
  return qpsk_ber(std::pow(10.0, ebn0_db(rsl_dbm) / 10.0));
}

double BlockErrorModel::block_error_probability(double rsl_dbm) const {
  // 1 - (1 - ber)^n = -expm1(n log1p(-ber)): exact for tiny BER, 1 - 2^-n at 0.5.
  const double b = ber(rsl_dbm);
  return -std::expm1(static_cast<double>(params_.bits_per_block) * std::log1p(-b));
}

bool BlockErrorModel::defect(double rsl_dbm) const {
  return rsl_dbm < params_.rx_threshold_dbm - params_.defect_margin_db;
}

SecondResult BlockErrorModel::second(double mean_rsl_dbm) {
  const bool lof = defect(mean_rsl_dbm);
  return draw(lof ? 1.0 : block_error_probability(mean_rsl_dbm), lof);
}

SecondResult BlockErrorModel::draw(double block_error_probability, bool defect) {
  const int n = params_.blocks_per_second;
  const double p = std::isnan(block_error_probability) ? 1.0 : std::clamp(block_error_probability, 0.0, 1.0);
  int errored = 0;
  if (p >= 1.0) {
    errored = n;
  } else if (p > 0.0) {
    std::binomial_distribution<int> dist(n, p);
    errored = std::clamp(dist(rng_), 0, n);
  }
  return {n, errored, defect};
}

// ---------------------------------------------------------------- G826Counts

double G826Counts::esr() const { return ratio(es, available_s); }
double G826Counts::sesr() const { return ratio(ses, available_s); }
double G826Counts::bber() const { return ratio(bbe, bber_blocks); }

// ---------------------------------------------------------------- G826Counters

SecondClass G826Counters::classify(const SecondResult& s) {
  if (s.blocks < 0 || s.errored_blocks < 0 || s.errored_blocks > s.blocks) {
    throw std::invalid_argument("G826Counters: blocks < 0 or errored_blocks outside 0..blocks");
  }
  SecondClass c;
  // 30 % exactly, in integers: errored / blocks >= 3 / 10.
  const bool severe = s.blocks > 0 && 10 * static_cast<int64_t>(s.errored_blocks) >=
                                          3 * static_cast<int64_t>(s.blocks);
  c.ses = s.defect || severe;
  c.es = c.ses || s.errored_blocks > 0;
  return c;
}

void G826Counters::count_available(G826Counts& counts, const SecondResult& s, const SecondClass& c) {
  ++counts.available_s;
  if (c.es) ++counts.es;
  if (c.ses) {
    ++counts.ses;  // its errored blocks are not background errors
  } else {
    counts.bbe += s.errored_blocks;
    counts.bber_blocks += s.blocks;
  }
}

void G826Counters::resolve_pending(G826Counts& counts) const {
  if (available_) {
    // A run of 1..9 SES that did not reach 10: available SES.
    for (const auto& p : pending_) count_available(counts, p.s, p.c);
    if (pending_seconds() >= kSepMinSes) ++counts.sep;
  } else {
    // A run of 1..9 non-SES that did not reach 10: still unavailable.
    counts.uas += pending_seconds();
  }
}

SecondClass G826Counters::add(const SecondResult& s) {
  const SecondClass c = classify(s);
  ++seconds_;
  if (available_) {
    if (c.ses) {
      pending_.push_back({s, c});
      if (pending_seconds() == kTransitionSeconds) {
        // Unavailable from the first of these 10 SES: none of them is available time.
        committed_.uas += kTransitionSeconds;
        pending_.clear();
        available_ = false;
      }
    } else {
      resolve_pending(committed_);  // the SES run (if any) ended: available SES (maybe a SEP)
      pending_.clear();
      count_available(committed_, s, c);
    }
  } else {
    if (c.ses) {
      resolve_pending(committed_);  // the non-SES run (if any) ended short of 10: unavailable
      pending_.clear();
      ++committed_.uas;
    } else {
      pending_.push_back({s, c});
      if (pending_seconds() == kTransitionSeconds) {
        // Available from the first of these 10 non-SES: all of them count.
        for (const auto& p : pending_) count_available(committed_, p.s, p.c);
        pending_.clear();
        available_ = true;
      }
    }
  }
  return c;
}

G826Counts G826Counters::provisional() const {
  G826Counts counts = committed_;
  resolve_pending(counts);
  return counts;
}

const G826Counts& G826Counters::flush() {
  resolve_pending(committed_);
  pending_.clear();
  return committed_;
}

// ---------------------------------------------------------------- LinkQualityMonitor

LinkQualityMonitor::LinkQualityMonitor(const LinkQualityParams& params, uint64_t seed,
                                       const LinkQualityMonitorParams& monitor)
    : model_(params, seed), monitor_(monitor) {
  if (!(monitor.defect_persistence_s >= 0.0) || !std::isfinite(monitor.defect_persistence_s)) {
    throw std::invalid_argument("LinkQualityMonitor: defect_persistence_s < 0");
  }
}

void LinkQualityMonitor::accumulate(double dt_s, double rsl_dbm) {
  if (!(dt_s > 0.0)) return;
  in_second_s_ += dt_s;
  rsl_time_sum_ += rsl_dbm * dt_s;
  if (model_.defect(rsl_dbm)) {
    p_time_sum_ += dt_s;  // frame lost: every block errored
    below_run_s_ += dt_s;
    if (below_run_s_ + kTimeTolerance >= monitor_.defect_persistence_s) defect_in_second_ = true;
  } else {
    p_time_sum_ += dt_s * block_error_({rsl_dbm}, [&] { return model_.block_error_probability(rsl_dbm); });
    below_run_s_ = 0.0;
  }
}

LinkQualityRecord LinkQualityMonitor::close_second() {
  const double p = in_second_s_ > 0.0 ? p_time_sum_ / in_second_s_ : 0.0;
  const SecondResult s = model_.draw(p, defect_in_second_);
  const SecondClass c = counters_.add(s);
  ++seconds_closed_;

  LinkQualityRecord r;
  r.utime = monitor_.start_utime + seconds_closed_ * 1'000'000;
  r.rsl_dbm = in_second_s_ > 0.0 ? rsl_time_sum_ / in_second_s_ : 0.0;
  r.block_error_ratio = ratio(s.errored_blocks, s.blocks);
  r.second_es = c.es ? 1 : 0;
  r.second_ses = c.ses ? 1 : 0;
  r.available = counters_.available_now() ? 1 : 0;
  const G826Counts counts = monitor_.publish_committed ? counters_.committed() : counters_.provisional();
  r.es = saturate_i32(counts.es);
  r.ses = saturate_i32(counts.ses);
  r.bbe = saturate_i32(counts.bbe);
  r.uas = saturate_i32(counts.uas);
  r.available_s = saturate_i32(counts.available_s);
  r.esr = counts.esr();
  r.sesr = counts.sesr();
  r.bber = counts.bber();

  in_second_s_ = 0.0;
  rsl_time_sum_ = 0.0;
  p_time_sum_ = 0.0;
  // below_run_s_ is kept: a defect still going on marks the next second from
  // its first step below the level.
  defect_in_second_ = false;
  return r;
}

std::optional<LinkQualityRecord> LinkQualityMonitor::step(double dt_s, double rsl_true_dbm) {
  if (!(dt_s >= 0.0) || !std::isfinite(dt_s)) {
    throw std::invalid_argument("LinkQualityMonitor::step: dt_s must be finite and >= 0");
  }
  std::optional<LinkQualityRecord> out;
  double remaining = dt_s;
  while (in_second_s_ + remaining + kTimeTolerance >= 1.0) {
    // The rest of the second, or all of the step if it ends within the
    // tolerance of the boundary (no sliver of it leaks into the next second).
    const double to_boundary = std::max(1.0 - in_second_s_, 0.0);
    const double part = remaining <= to_boundary + kTimeTolerance ? remaining : to_boundary;
    accumulate(part, rsl_true_dbm);
    remaining -= part;
    out = close_second();
  }
  accumulate(remaining, rsl_true_dbm);
  return out;
}

}  // namespace aa::plant
