#include "aa/plant/encoder.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace aa::plant {
namespace {
constexpr double kTwoPow32 = 4294967296.0;
}  // namespace

QuadratureEncoderModel::QuadratureEncoderModel(const EncoderParams& params) : params_(params) {
  if (params.counts_per_rev <= 0) throw std::invalid_argument("EncoderParams: counts_per_rev must be > 0");
}

int32_t QuadratureEncoderModel::counts(double motor_angle_rad) const {
  if (!std::isfinite(motor_angle_rad)) throw std::domain_error("QuadratureEncoderModel: angle not finite");
  return last_counts_({motor_angle_rad}, [&] { return counts_uncached(motor_angle_rad); });
}

int32_t QuadratureEncoderModel::counts_uncached(double motor_angle_rad) const {
  const double whole = std::floor(motor_angle_rad / (2.0 * std::numbers::pi) * params_.counts_per_rev);
  // Within int32 (every angle short of 2^31 counts from zero) the register
  // value is the count itself: what the reduction below gives, without fmod.
  if (whole > -2147483648.0 && whole < 2147483648.0) return static_cast<int32_t>(whole);
  // Reduce to [0, 2^32) in double (exact for integer values), then let the
  // unsigned -> signed conversion (modular since C++20) give the register value.
  double wrapped = std::fmod(whole, kTwoPow32);
  if (wrapped < 0.0) wrapped += kTwoPow32;
  return static_cast<int32_t>(static_cast<uint32_t>(wrapped));
}

double QuadratureEncoderModel::motor_rad_per_count() const {
  return 2.0 * std::numbers::pi / params_.counts_per_rev;
}

double QuadratureEncoderModel::load_deg_per_count(double gear_ratio) const {
  return 360.0 / params_.counts_per_rev * gear_ratio;
}

}  // namespace aa::plant
