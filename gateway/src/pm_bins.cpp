#include "aa/gw/pm_bins.hpp"

namespace aa::gw {

G826Counts& G826Counts::operator+=(const G826Counts& other) {
  es += other.es;
  ses += other.ses;
  bbe += other.bbe;
  uas += other.uas;
  return *this;
}

void PmBin::roll(int64_t unix_s) {
  const int64_t start = unix_s - unix_s % interval_s_;  // unix_s >= 0: UTC-aligned
  if (start_s_ < 0) {
    start_s_ = start;
    return;
  }
  if (start <= start_s_) return;  // the same interval (or the clock stepped back: stay)
  previous_ = start == start_s_ + interval_s_ ? current_ : G826Counts{};
  current_ = {};
  start_s_ = start;
}

void PmBin::add(const G826Counts& delta, int64_t unix_s) {
  roll(unix_s);
  current_ += delta;
}

void G826Tracker::on_sample(const aamsg::link_quality_t& sample, int64_t unix_s) {
  const G826Counts now{sample.es, sample.ses, sample.bbe, sample.uas};
  // A new run (first record, or simulated time went back): its counts
  // belong to this interval only if the run has just begun (its first
  // second); otherwise they are a baseline counted before the gateway saw it.
  const bool new_run = !total_ || sample.utime < last_utime_;
  G826Counts delta;
  if (new_run) {
    if (sample.utime <= 1'000'000) delta = now;
  } else {
    delta = {now.es - total_->es, now.ses - total_->ses, now.bbe - total_->bbe, now.uas - total_->uas};
  }
  total_ = now;
  last_utime_ = sample.utime;
  bin_15min_.add(delta, unix_s);
  bin_24h_.add(delta, unix_s);
}

void G826Tracker::roll(int64_t unix_s) {
  bin_15min_.roll(unix_s);
  bin_24h_.roll(unix_s);
}

}  // namespace aa::gw
