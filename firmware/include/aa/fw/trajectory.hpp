#pragma once
// Near-time-optimal rest-to-rest reference for one axis, shaped by the axis's
// own dynamics so the position loop that follows it is never driven into
// saturation (and so never winds up).
//
// Model of the axis at the load (identified at installation, see AxisModel):
//     theta'' = b u - a theta'          (u: armature volts, theta: deg)
// The reference is this model driven by u_ref in [-u_max, +u_max] with
// u_max a fraction of the supply (the rest is the feedback's headroom). It
// accelerates at full u_max until it meets the deceleration curve (the speed
// from which a full -u_max brake stops exactly at the target), then follows
// that curve down to rest. That is the bang-bang time-optimal move of the
// model, stretched only by the headroom. u_ref is also the feed-forward
// voltage: the feedback only corrects what the model does not know.
//
// The deceleration curve (BrakingCurve, below) is the exact solution of the
// same discrete law the reference uses, braking backwards in time from rest,
// in closed form: no table in RAM, no logarithm at run time, and a
// configure() (or the limit guard's curve at new gains) of a few hundred
// instructions.
//
// Fixed-point formats:
//   positions  Q31.32 deg in int64 ("wide"); Q16.16 deg at the interface
//   rates      Q31.32 deg/s in int64; Q16.16 deg/s at the interface
//   volts      Q16.16 V
//   model a    Q16.16 1/s;  model b  Q16.16 deg/s^2 per V
//   curve points: distance Q16.16 deg, rate Q16.16 deg/s (BrakingCurve)
// Overflow: every product is done in 64 bits and saturated (sat_mul_wide /
// sat_add64); interface values saturate to the Q16.16 range.
#include <cstdint>

#include "aa/fw/fixed_point.hpp"
#include "aa/hal/status.hpp"

namespace aa::fw {

struct AxisModel {
  Q16_16 pole_a_per_s{};      // a: (Dm + Kt Kb / Ra) / Jm, > 0
  Q16_16 gain_dps2_per_v{};   // b: Kt/(Ra Jm) x gear ratio, in deg/s^2 per V, > 0
};

struct TrajectoryConfig {
  AxisModel model;
  Q16_16 u_max_v{};            // reference drive, V: below the supply, leaving headroom
  Q16_16 rate_limit_dps{};     // cruise-rate cap, deg/s (0: only the model's own limit b u_max / a)
  uint32_t tick_hz = 1000;     // update() rate
};

// The braking curve of an axis model at a drive voltage u: the fastest rate
// from which a full -u brake stops within a distance, and its inverse.
// Braking runs forward, one tick h = 1 / tick_hz at a time, as
//     v' = v r - b u h,   r = 1 - a h        (Trajectory::update()'s law)
// so backwards from rest the rate after k ticks is v_k = V (r^-k - 1), with
// V = b u / a the model's top rate, and the distance left at the start of
// those k ticks (their travel, the last tick's own included) is
//     D_k = h (v_1 + ... + v_k) = v_k / a - h V k.
// With s = ln(1 + v / V) = k ln(1 / r), k taken as real:
//     D(s) = (V / a) (e^s - 1) - (V / a) s / g,
//     g = ln(1 / r) / (a h) = 1 + y/2 + y^2/3 + ...   (y = a h)
// The curve's points are s_j = j ln2 / 128, j = 0 .. 128 (v from 0 to V;
// uniform in s, as the tabulated curve's points were uniform in ticks),
// with e^s_j = 2^(j / 128) from two constant tables (2^(i / 16) and
// 2^(i / 128): 25 words of flash). Between points the rate is linear in the
// distance (the chord of a concave curve: never above it), below the first
// point it is v_1 sqrt(d / d_1) (quadratic braking near rest).
// Formats: V, and the rates, Q16.16 deg/s; V / a, and the distances, Q16.16
// deg; e^s_j - 1 Q1.31 (0 .. 1); the per-point step (V / a) ln2 / (128 g)
// Q31.32 deg. V and V / a saturate to the Q16.16 range (a curve that long
// is no longer exact; it stays monotonic), every product is formed in 64
// bits (|.| <= 2^62) and rounded to nearest.
class BrakingCurve {
 public:
  static constexpr int kLastPoint = 128;
  // a, b, u > 0 and 100 <= tick_hz <= 10000. A pole at or beyond the tick
  // rate (a h >= 63/64: r = 1 - a h <= 0, no discrete braking law) gets
  // g as at a h = 63/64 (its series then needs at most about 1 400 terms).
  static bool accepts(const AxisModel& model, Q16_16 u_v, uint32_t tick_hz);
  // The curve at u for a config that accepts() takes (else nothing changes).
  void configure(const AxisModel& model, Q16_16 u_v, uint32_t tick_hz);

  // The fastest rate from which braking stops within distance_q16 (>= 0):
  // V at and beyond the curve's last point (its distance from V).
  int32_t rate_q16(int32_t distance_q16) const;
  // The distance braking takes from rate_q16 (>= 0): the last point's from
  // V and faster.
  int32_t distance_q16(int32_t rate_q16) const;
  // rate_q16() of a distance (<= 0: 0), the servo's limit guard.
  Q16_16 braking_rate_dps(Q16_16 distance_deg) const;
  Q16_16 top_rate_dps() const { return Q16_16::from_raw(top_q16_); }

  // Point j of the curve (0 <= j <= kLastPoint): its rate and distance.
  int32_t point_rate_q16(int j) const;
  int32_t point_distance_q16(int j) const;

 private:
  // The last point j < kLastPoint with key(j) <= value, for a key rising
  // with j whose point 0 is at or below value and kLastPoint above it: a
  // bisection, 7 evaluations of key.
  template <class Key>
  static int last_point_at_or_below(Key key, int32_t value) {
    int low = 0;            // key(low) <= value
    int high = kLastPoint;  // key(high) > value
    while (high - low > 1) {
      const int mid = (low + high) / 2;
      (key(mid) <= value ? low : high) = mid;
    }
    return low;
  }
  int32_t top_q16_ = 0;    // V, Q16.16 deg/s
  int32_t span_q16_ = 0;   // V / a, Q16.16 deg
  int64_t step_w_ = 0;     // (V / a) ln2 / (128 g), Q31.32 deg per point
};

class Trajectory {
 public:
  // Validates (BrakingCurve::accepts(), rate_limit_dps >= 0) and sets up the
  // deceleration curve. out_of_range on a bad config (the old one is kept).
  hal::Status configure(const TrajectoryConfig& config);
  // Whether configure() takes config.
  static bool accepts(const TrajectoryConfig& config);

  // Starts (or re-aims) the reference at target, from the current reference
  // state: a new target mid-move is smooth. rate_limit_dps > 0 caps this
  // move's cruise rate below the configured cap (a sweep slowed to the RSL
  // reading's rate); 0 moves at the configured cap.
  void set_target(Q16_16 target_deg, Q16_16 rate_limit_dps = Q16_16{});
  // Places the reference at rest at position (no motion), e.g. on enable.
  void reset(Q16_16 position_deg);
  // Re-aims at the point where braking at -u_max from the present rate ends,
  // and returns it: the smoothest stop the axis can make.
  Q16_16 stop();

  // One tick: advances the reference.
  void update();

  Q16_16 position_deg() const { return from_wide<16>(position_w_); }
  Q16_16 rate_dps() const { return from_wide<16>(rate_w_); }
  Q16_16 drive_v() const { return drive_v_; }   // u_ref, the feed-forward
  Q16_16 target_deg() const { return from_wide<16>(target_w_); }
  bool done() const { return done_; }           // at rest on the target
  const BrakingCurve& curve() const { return curve_; }

 private:
  // Rate from which braking at -u_max stops within distance_w (Q31.32 deg).
  int64_t braking_rate_w(int64_t distance_w) const;
  // Inverse: distance braking at -u_max takes from rate_w (Q31.32 deg/s, >= 0).
  int64_t braking_distance_w(int64_t rate_w) const;

  TrajectoryConfig config_{};
  int64_t rate_cap_w_ = 0;    // the configured cap
  int64_t move_cap_w_ = 0;    // this move's: <= rate_cap_w_
  BrakingCurve curve_;        // at u_max
  int64_t position_w_ = 0;
  int64_t rate_w_ = 0;
  int64_t target_w_ = 0;
  Q16_16 drive_v_{};
  bool done_ = true;
};

}  // namespace aa::fw
