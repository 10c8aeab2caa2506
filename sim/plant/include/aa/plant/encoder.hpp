#pragma once
// Quadrature encoder on a motor shaft, decoded x4 by a timer peripheral.
#include <cstdint>

#include "aa/plant/last_call.hpp"

namespace aa::plant {

// A 16384-line encoder (or a 16-bit magnetic one with an ABI output) decoded
// x4: 0.00137 deg/count at the horizontal load (gear 1/4) and 0.00785 deg/count
// at the vertical load (gear 100/70). 0.05 deg per count would meet the
// pointing budget, but the servo's observer and in-position test need the
// rate of a joint that must be still when the relay leaves it, and with the
// vertical gear stepping up, a 4096-line encoder gives only 0.031 deg there.
inline constexpr int32_t kDefaultCountsPerRev = 65536;

struct EncoderParams {
  /** Counts per motor-shaft revolution after x4 decoding, counts/rev (> 0). */
  int32_t counts_per_rev = kDefaultCountsPerRev;
};

class QuadratureEncoderModel {
 public:
  // Throws std::invalid_argument if counts_per_rev <= 0.
  explicit QuadratureEncoderModel(const EncoderParams& params = {});

  // Counter value at this motor angle: the count whose interval contains the
  // angle (floor, as a decoder only steps on an edge), wrapped modulo 2^32
  // like the hardware counter. Positive angle, positive counts. Throws
  // std::domain_error if the angle is not finite.
  int32_t counts(double motor_angle_rad) const;

  double motor_rad_per_count() const;
  // Resolution at the load for a gear ratio (load angle / motor angle).
  double load_deg_per_count(double gear_ratio) const;

  const EncoderParams& params() const { return params_; }

 private:
  int32_t counts_uncached(double motor_angle_rad) const;

  EncoderParams params_;
  mutable LastCall<1, int32_t> last_counts_;  // the firmware reads a shaft at rest over and over
};

}  // namespace aa::plant
