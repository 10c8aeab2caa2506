#pragma once
// ITU-T G.826 counts in the bins a radio's performance monitoring keeps them
// (RFC 8561 error-performance-statistics, the vendor PM MIBs): the current
// and the previous 15-minute and 24-hour intervals, aligned to UTC (a
// 15-minute bin starts at :00, :15, :30, :45; a 24-hour bin at 00:00 UTC).
// The simulator publishes cumulative counts once a second (AA_LINK_QUALITY);
// the tracker bins their increments by the gateway's wall clock.
#include <cstdint>
#include <optional>

#include "aamsg/link_quality_t.hpp"

namespace aa::gw {

struct G826Counts {
  int64_t es = 0;   // [s] errored seconds
  int64_t ses = 0;  // [s] severely errored seconds
  int64_t bbe = 0;  // [count] background block errors
  int64_t uas = 0;  // [s] unavailable seconds
  G826Counts& operator+=(const G826Counts& other);
  bool operator==(const G826Counts&) const = default;
};

class PmBin {
 public:
  explicit PmBin(int64_t interval_s) : interval_s_(interval_s) {}
  // Moves to the interval holding unix_s; the one it leaves becomes the
  // previous bin (an empty one if whole intervals passed without counts).
  void roll(int64_t unix_s);
  void add(const G826Counts& delta, int64_t unix_s);

  int64_t interval_s() const { return interval_s_; }
  bool started() const { return start_s_ >= 0; }
  int64_t current_start_s() const { return start_s_; }
  const G826Counts& current() const { return current_; }
  // The last completed interval, once one has completed.
  const std::optional<G826Counts>& previous() const { return previous_; }

 private:
  int64_t interval_s_;
  int64_t start_s_ = -1;
  G826Counts current_;
  std::optional<G826Counts> previous_;
};

class G826Tracker {
 public:
  // One AA_LINK_QUALITY record, received at unix_s (UTC seconds).
  void on_sample(const aamsg::link_quality_t& sample, int64_t unix_s);
  void roll(int64_t unix_s);

  // The simulator run's cumulative counts (a counter: it restarts with the run).
  const std::optional<G826Counts>& total() const { return total_; }
  const PmBin& bin_15min() const { return bin_15min_; }
  const PmBin& bin_24h() const { return bin_24h_; }

 private:
  std::optional<G826Counts> total_;
  int64_t last_utime_ = 0;
  PmBin bin_15min_{15 * 60};
  PmBin bin_24h_{24 * 60 * 60};
};

}  // namespace aa::gw
