#pragma once
// Online estimate of the RSL reading's noise, from consecutive raw readings
// taken while the mount is still: for white noise of rms sigma on a level
// that changes slowly, the difference of two consecutive readings has the
// variance 2 sigma^2. An exponentially weighted mean of d^2 / 2 over the
// last ~kWeight readings gives sigma^2; the supervisor sizes its averages,
// probes and sweep speeds from it (docs: alignment parameters).
//
// Units and formats: readings in cdBm (int32), variance in cdB^2 as Q24.8
// in int64 (|d| is clamped to kMaxStepCdb, so d^2 < 2^27 and the mean stays
// below 2^35: no overflow). A difference larger than 4 sigma + 1 dB (a step
// of the level: a slip, a gust) is clamped to that, so one step does not
// inflate the estimate, while real noise growth still raises it within a
// few dozen readings.
#include <cstdint>

#include "aa/fw/rsl_monitor.hpp"

namespace aa::fw {

class RslNoise {
 public:
  static constexpr int64_t kWeight = 64;       // readings in the exponential mean
  static constexpr int32_t kMaxStepCdb = 10000;

  // Starts from a prior (the reading's data-sheet noise), cdB rms.
  void reset(int32_t prior_rms_cdb);
  // A raw reading; still: the mount has not moved since the previous one.
  // Only consecutive seqs (no missed sample between) are compared.
  void add(const RslReading& reading, bool still);
  // The estimate, cdB rms (>= 0).
  int32_t rms_cdb() const;

 private:
  int64_t variance_q8_ = 0;  // cdB^2, Q24.8
  bool have_last_ = false;
  uint32_t last_seq_ = 0;
  int32_t last_cdbm_ = 0;
};

}  // namespace aa::fw
