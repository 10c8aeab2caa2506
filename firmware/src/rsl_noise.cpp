#include "aa/fw/rsl_noise.hpp"

#include <algorithm>

#include "aa/fw/isqrt.hpp"

namespace aa::fw {

void RslNoise::reset(int32_t prior_rms_cdb) {
  const int64_t prior = std::clamp<int32_t>(prior_rms_cdb, 0, kMaxStepCdb);
  variance_q8_ = prior * prior * 256;
  have_last_ = false;
}

void RslNoise::add(const RslReading& reading, bool still) {
  const bool consecutive = have_last_ && reading.seq == last_seq_ + 1u;
  if (still && consecutive && reading.status == RslStatus::ok) {
    const int32_t limit = std::min<int32_t>(4 * rms_cdb() + 100, kMaxStepCdb);
    const int64_t d = std::clamp<int32_t>(reading.cdbm - last_cdbm_, -limit, limit);
    variance_q8_ += (d * d * 128 - variance_q8_) / kWeight;  // d^2 / 2 in Q8
  }
  have_last_ = reading.status == RslStatus::ok;
  last_seq_ = reading.seq;
  last_cdbm_ = reading.cdbm;
}

int32_t RslNoise::rms_cdb() const {
  return static_cast<int32_t>(isqrt(static_cast<uint64_t>(std::max<int64_t>(variance_q8_, 0) / 256)));
}

}  // namespace aa::fw
