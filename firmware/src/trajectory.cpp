#include "aa/fw/trajectory.hpp"

#include <algorithm>

#include "aa/fw/isqrt.hpp"

namespace aa::fw {
namespace {

int64_t div_round(int64_t num, int64_t den) { return sat_div_shifted(num, den, 0); }

int64_t wide_times(int64_t wide, Q16_16 factor) { return sat_mul_wide<16>(wide, factor.raw()); }

int32_t to_q16(int64_t wide) { return sat_i32(rshift_round(wide, kWideFracBits - 16)); }

// 2^(i / 16), i = 0 .. 16, Q2.30, and 2^(i / 128), i = 0 .. 7, Q1.31 (rounded
// to nearest; tests/firmware/trajectory_test.cpp checks them against exp2).
constexpr uint32_t kExp2Sixteenths[17] = {1073741824, 1121280436, 1170923762, 1222764986, 1276901417, 1333434672,
                                          1392470869, 1454120821, 1518500250, 1585730000, 1655936265, 1729250827,
                                          1805811301, 1885761398, 1969251188, 2056437387, 2147483648};
constexpr uint32_t kExp2Eighths128[8] = {2147483648, 2159144272, 2170868212, 2182655811,
                                         2194507417, 2206423375, 2218404036, 2230449750};
constexpr int64_t kLn2Over128Q32 = 23258160;  // ln2 / 128, Q0.32

// e^(s_j) - 1 = 2^(j / 128) - 1, Q1.31 (0 .. 2^31), 0 <= j <= 128.
int64_t curve_e(int j) {
  const auto u = static_cast<unsigned>(j);
  const uint64_t product = uint64_t{kExp2Sixteenths[u >> 3]} * kExp2Eighths128[u & 7];  // Q3.61, < 2^63
  return static_cast<int64_t>(rshift_round(static_cast<int64_t>(product >> 1), 29)) - (int64_t{1} << 31);
}

// round(x * e / 2^31) for |x| < 2^31 and 0 <= e <= 2^31: |.| <= 2^62.
int64_t times_e(int32_t x, int64_t e) { return rshift_round(int64_t{x} * e, 31); }

}  // namespace

bool BrakingCurve::accepts(const AxisModel& model, Q16_16 u_v, uint32_t tick_hz) {
  const Q16_16 zero{};
  return model.pole_a_per_s > zero && model.gain_dps2_per_v > zero && u_v > zero && tick_hz >= 100 &&
         tick_hz <= 10000;
}

void BrakingCurve::configure(const AxisModel& model, Q16_16 u_v, uint32_t tick_hz) {
  if (!accepts(model, u_v, tick_hz)) return;
  // V = b u / a and V / a, in Q31.32 first, then saturated to Q16.16.
  const int64_t b_u_w = wide_times(to_wide(u_v), model.gain_dps2_per_v);
  const int64_t top_w = sat_div_shifted(b_u_w, model.pole_a_per_s.raw(), 16);
  top_q16_ = to_q16(top_w);
  span_q16_ = to_q16(sat_div_shifted(top_w, model.pole_a_per_s.raw(), 16));
  // g = 1 + y/2 + y^2/3 + ..., y = a h in Q0.32 (at most 63/64 2^32): the terms
  // y^n shrink by 63/64 at least, so the sum stops within about 1 400 terms
  // (3 for the default axes). Q32.32; y^n y < 2^64.
  constexpr uint64_t kMaxYQ32 = (uint64_t{63} << 32) / 64;
  const uint64_t y_q32 = std::min(static_cast<uint64_t>(sat_div_shifted(model.pole_a_per_s.raw(), tick_hz, 16)), kMaxYQ32);
  uint64_t g_q32 = uint64_t{1} << 32;
  for (uint64_t power = y_q32, n = 2; power != 0; power = (power * y_q32) >> 32, ++n) g_q32 += power / n;
  step_w_ = sat_div_shifted(int64_t{span_q16_} * kLn2Over128Q32, static_cast<int64_t>(g_q32), 16);
}

int32_t BrakingCurve::point_rate_q16(int j) const { return static_cast<int32_t>(times_e(top_q16_, curve_e(j))); }

int32_t BrakingCurve::point_distance_q16(int j) const {
  // step_w_ < 2^40 (span < 2^31 LSB, ln2 / 128 < 2^-7, g >= 1): j step_w_ < 2^47.
  const int64_t distance = times_e(span_q16_, curve_e(j)) - rshift_round(step_w_ * j, 16);
  return sat_i32(std::max<int64_t>(distance, 0));
}

int32_t BrakingCurve::rate_q16(int32_t distance_q16) const {
  if (distance_q16 <= 0) return 0;
  if (distance_q16 >= point_distance_q16(kLastPoint)) return top_q16_;
  // The first point whose distance is beyond distance_q16 (point 0's is 0).
  const int low = last_point_at_or_below([this](int j) { return point_distance_q16(j); }, distance_q16);
  const int high = low + 1;
  const int64_t d0 = point_distance_q16(low);
  const int64_t d1 = point_distance_q16(high);
  const int64_t v1 = point_rate_q16(high);
  if (low == 0) {
    // Near rest the braking distance is quadratic in the rate: v = v1 sqrt(d / d1), d < d1.
    const auto ratio_q32 = static_cast<uint64_t>(sat_div_shifted(distance_q16, d1, 32));
    return static_cast<int32_t>(rshift_round(v1 * static_cast<int64_t>(isqrt(ratio_q32)), 16));
  }
  const int64_t v0 = point_rate_q16(low);
  return static_cast<int32_t>(v0 + div_round((v1 - v0) * (distance_q16 - d0), d1 - d0));
}

int32_t BrakingCurve::distance_q16(int32_t rate_q16) const {
  if (rate_q16 <= 0) return 0;
  if (rate_q16 >= point_rate_q16(kLastPoint)) return point_distance_q16(kLastPoint);
  const int low = last_point_at_or_below([this](int j) { return point_rate_q16(j); }, rate_q16);
  const int high = low + 1;
  const int64_t d1 = point_distance_q16(high);
  const int64_t v1 = point_rate_q16(high);
  if (low == 0) {
    // Quadratic near rest (as in rate_q16): d = d1 (v / v1)^2, v < v1.
    const int64_t ratio_q31 = sat_div_shifted(rate_q16, v1, 31);
    return static_cast<int32_t>(rshift_round(d1 * rshift_round(ratio_q31 * ratio_q31, 31), 31));
  }
  const int64_t d0 = point_distance_q16(low);
  const int64_t v0 = point_rate_q16(low);
  return static_cast<int32_t>(d0 + div_round((d1 - d0) * (rate_q16 - v0), v1 - v0));
}

Q16_16 BrakingCurve::braking_rate_dps(Q16_16 distance_deg) const {
  return Q16_16::from_raw(rate_q16(distance_deg.raw()));
}

bool Trajectory::accepts(const TrajectoryConfig& config) {
  return BrakingCurve::accepts(config.model, config.u_max_v, config.tick_hz) && config.rate_limit_dps >= Q16_16{};
}

hal::Status Trajectory::configure(const TrajectoryConfig& config) {
  if (!accepts(config)) return hal::Status::out_of_range;
  config_ = config;
  curve_.configure(config.model, config.u_max_v, config.tick_hz);
  // The model's own top rate b u_max / a; the reference never quite reaches it.
  const int64_t top_rate_w = to_wide(curve_.top_rate_dps());
  rate_cap_w_ = config.rate_limit_dps > Q16_16{} ? std::min(to_wide(config.rate_limit_dps), top_rate_w) : top_rate_w;
  move_cap_w_ = rate_cap_w_;
  reset(position_deg());
  return hal::Status::ok;
}

int64_t Trajectory::braking_rate_w(int64_t distance_w) const {
  // Beyond the curve's last point its rate is V, above any cap.
  return std::min(int64_t{curve_.rate_q16(to_q16(distance_w))} * (int64_t{1} << (kWideFracBits - 16)), move_cap_w_);
}

int64_t Trajectory::braking_distance_w(int64_t rate_w) const {
  return int64_t{curve_.distance_q16(to_q16(rate_w))} * (int64_t{1} << (kWideFracBits - 16));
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
