#include "aa/fw/trajectory.hpp"

#include <algorithm>

#include "aa/fw/isqrt.hpp"

namespace aa::fw {
namespace {

int64_t div_round(int64_t num, int64_t den) { return sat_div_shifted(num, den, 0); }

int64_t wide_times(int64_t wide, Q16_16 factor) { return sat_mul_wide<16>(wide, factor.raw()); }

int32_t to_q16(int64_t wide) { return sat_i32(rshift_round(wide, kWideFracBits - 16)); }

}  // namespace

bool Trajectory::accepts(const TrajectoryConfig& config) {
  const Q16_16 zero{};
  return config.model.pole_a_per_s > zero && config.model.gain_dps2_per_v > zero && config.u_max_v > zero &&
         config.rate_limit_dps >= zero && config.tick_hz >= 100 && config.tick_hz <= 10000;
}

hal::Status Trajectory::configure(const TrajectoryConfig& config) {
  if (!accepts(config)) return hal::Status::out_of_range;
  const Q16_16 zero{};
  config_ = config;
  const int64_t hz = config.tick_hz;
  // The model's own top rate b u_max / a; the reference never quite reaches it.
  const int64_t b_u_w = wide_times(to_wide(config.u_max_v), config.model.gain_dps2_per_v);  // deg/s^2
  const int64_t top_rate_w = sat_div_shifted(b_u_w, config.model.pole_a_per_s.raw(), 16);
  rate_cap_w_ = config.rate_limit_dps > zero ? std::min(to_wide(config.rate_limit_dps), top_rate_w) : top_rate_w;

  // Braking at -u_max runs forward as v' = v (1 - a h) - b u_max h, p' = p + v' h.
  // Backwards from rest: v = (v' + b u_max h) / (1 - a h). The table pairs the
  // rate v reached in a tick with the distance left at the start of that tick
  // (braking distance from v, plus the tick's own travel v h), which is what
  // update() looks up: the rate it may reach this tick for the distance it has.
  const int64_t brake_step_w = div_round(b_u_w, hz);                                 // b u_max h
  const int64_t keep_q32 = (int64_t{1} << 32) - div_round(config.model.pole_a_per_s.raw() * (int64_t{1} << 16), hz);
  const auto step_back = [&](int64_t& rate_w, int64_t& distance_w) {
    rate_w = sat_div_shifted(sat_add64(rate_w, brake_step_w), keep_q32, 32);
    distance_w = sat_add64(distance_w, div_round(rate_w, hz));
  };
  int steps = 0;
  for (int64_t rate_w = 0, distance_w = 0; rate_w < rate_cap_w_ && steps < 1000000; ++steps) step_back(rate_w, distance_w);
  const int stride = std::max(1, (steps + kCurvePoints - 2) / (kCurvePoints - 1));
  curve_points_ = 1;
  curve_distance_q16_[0] = 0;
  curve_rate_q16_[0] = 0;
  int64_t rate_w = 0;
  int64_t distance_w = 0;
  for (int k = 1; curve_points_ < kCurvePoints && rate_w < rate_cap_w_; ++k) {
    step_back(rate_w, distance_w);
    if (k % stride == 0 || rate_w >= rate_cap_w_) {
      curve_distance_q16_[static_cast<std::size_t>(curve_points_)] = to_q16(distance_w);
      curve_rate_q16_[static_cast<std::size_t>(curve_points_)] = to_q16(rate_w);
      ++curve_points_;
    }
  }
  move_cap_w_ = rate_cap_w_;
  reset(position_deg());
  return hal::Status::ok;
}

int64_t Trajectory::braking_rate_w(int64_t distance_w) const {
  const int32_t d_q16 = to_q16(distance_w);
  if (curve_points_ < 2 || d_q16 >= curve_distance_q16_[static_cast<std::size_t>(curve_points_ - 1)]) {
    return move_cap_w_;
  }
  const auto first = curve_distance_q16_.begin();
  const auto upper = std::upper_bound(first + 1, first + curve_points_, d_q16);
  const auto i = static_cast<std::size_t>(upper - first);  // curve_distance[i-1] <= d < curve_distance[i]
  const int64_t d0 = curve_distance_q16_[i - 1];
  const int64_t d1 = curve_distance_q16_[i];
  const int64_t v0 = curve_rate_q16_[i - 1];
  const int64_t v1 = curve_rate_q16_[i];
  int64_t rate_q16 = 0;
  if (i == 1) {
    // Near rest the braking distance is quadratic in the rate: v = v1 sqrt(d / d1).
    rate_q16 = static_cast<int64_t>(isqrt(static_cast<uint64_t>(div_round(v1 * v1 * d_q16, d1))));
  } else {
    rate_q16 = v0 + div_round((v1 - v0) * (d_q16 - d0), d1 - d0);
  }
  return std::min(rate_q16 * (int64_t{1} << (kWideFracBits - 16)), move_cap_w_);
}

Q16_16 Trajectory::braking_rate_dps(Q16_16 distance_deg) const {
  if (distance_deg <= Q16_16{}) return Q16_16{};
  return from_wide<16>(braking_rate_w(to_wide(distance_deg)));
}

int64_t Trajectory::braking_distance_w(int64_t rate_w) const {
  const int32_t v_q16 = to_q16(rate_w);
  const auto last = static_cast<std::size_t>(curve_points_ - 1);
  if (curve_points_ < 2 || v_q16 >= curve_rate_q16_[last]) return int64_t{curve_distance_q16_[last]} << 16;
  const auto first = curve_rate_q16_.begin();
  const auto i = static_cast<std::size_t>(std::upper_bound(first + 1, first + curve_points_, v_q16) - first);
  const int64_t d0 = curve_distance_q16_[i - 1];
  const int64_t d1 = curve_distance_q16_[i];
  const int64_t v0 = curve_rate_q16_[i - 1];
  const int64_t v1 = curve_rate_q16_[i];
  // Quadratic near rest (as in braking_rate_w), linear between table points.
  const int64_t d_q16 = i == 1 ? div_round(d1 * v_q16 * v_q16, v1 * v1) : d0 + div_round((d1 - d0) * (v_q16 - v0), v1 - v0);
  return d_q16 * (int64_t{1} << (kWideFracBits - 16));
}

Q16_16 Trajectory::stop() {
  if (done_) return position_deg();
  const int64_t sign = rate_w_ < 0 ? -1 : 1;
  target_w_ = sat_add64(position_w_, sign * braking_distance_w(sign * rate_w_));
  return target_deg();
}

void Trajectory::set_target(Q16_16 target_deg, Q16_16 rate_limit_dps) {
  move_cap_w_ = rate_limit_dps > Q16_16{} ? std::min(to_wide(rate_limit_dps), rate_cap_w_) : rate_cap_w_;
  target_w_ = to_wide(target_deg);
  done_ = target_w_ == position_w_ && rate_w_ == 0;
}

void Trajectory::reset(Q16_16 position_deg) {
  position_w_ = to_wide(position_deg);
  target_w_ = position_w_;
  rate_w_ = 0;
  drive_v_ = Q16_16{};
  done_ = true;
}

void Trajectory::update() {
  if (done_) return;
  const int64_t hz = config_.tick_hz;
  const int64_t remaining_w = sat_sub64(target_w_, position_w_);
  const int64_t sign = remaining_w < 0 ? -1 : 1;
  const int64_t distance_w = sign * remaining_w;  // >= 0: work in the direction of the target
  const int64_t rate_w = sign * rate_w_;
  // Fastest rate from which the brake still stops on the target, but never
  // past the target within this tick.
  const int64_t wanted_rate_w = std::min(braking_rate_w(distance_w), sat_mul_wide<0>(distance_w, static_cast<int32_t>(hz)));
  // u such that v' = v + h (b u - a v) equals the wanted rate, within +-u_max.
  const int64_t accel_w = sat_add64(sat_mul_wide<0>(sat_sub64(wanted_rate_w, rate_w), static_cast<int32_t>(hz)),
                                    wide_times(rate_w, config_.model.pole_a_per_s));
  const int64_t u_max_w = to_wide(config_.u_max_v);
  const int64_t u_w = std::clamp(sat_div_shifted(accel_w, config_.model.gain_dps2_per_v.raw(), 16), -u_max_w, u_max_w);
  const int64_t new_accel_w = sat_sub64(wide_times(u_w, config_.model.gain_dps2_per_v),
                                        wide_times(rate_w, config_.model.pole_a_per_s));
  const int64_t new_rate_w = sat_add64(rate_w, div_round(new_accel_w, hz));
  const int64_t step_w = div_round(new_rate_w, hz);
  // Arrival: the last step lands within rounding of the target at a crawl.
  constexpr int64_t kArrivedW = int64_t{1} << 16;  // 2^-16 deg: one LSB of the Q16.16 curve table
  if (distance_w - step_w <= kArrivedW && distance_w - step_w >= -kArrivedW) {
    position_w_ = target_w_;
    rate_w_ = 0;
    drive_v_ = Q16_16{};
    done_ = true;
    return;
  }
  position_w_ = sat_add64(position_w_, sign * step_w);
  rate_w_ = sign * new_rate_w;
  drive_v_ = from_wide<16>(sign * u_w);
}

}  // namespace aa::fw
