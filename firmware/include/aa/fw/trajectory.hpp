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
// The deceleration curve is tabulated at configure() by integrating the
// braking model backwards in time from rest with the same discrete law the
// reference uses, so no logarithms are needed at run time.
//
// Fixed-point formats:
//   positions  Q31.32 deg in int64 ("wide"); Q16.16 deg at the interface
//   rates      Q31.32 deg/s in int64; Q16.16 deg/s at the interface
//   volts      Q16.16 V
//   model a    Q16.16 1/s;  model b  Q16.16 deg/s^2 per V
//   curve table: distance Q16.16 deg, rate Q16.16 deg/s
// Overflow: every product is done in 64 bits and saturated (sat_mul_wide /
// sat_add64); interface values saturate to the Q16.16 range.
#include <array>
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

class Trajectory {
 public:
  // Validates (a, b, u_max > 0, 100 <= tick_hz <= 10000) and tabulates the
  // deceleration curve. out_of_range on a bad config (the old one is kept).
  hal::Status configure(const TrajectoryConfig& config);
  // Whether configure() takes config: a check without the table (a
  // Trajectory is 1 KiB, too much for a check's stack frame).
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
  // The fastest rate from which braking at -u_max stops within distance_deg
  // (<= 0: none); the servo's limit guard reads it from a curve at full supply.
  Q16_16 braking_rate_dps(Q16_16 distance_deg) const;

 private:
  static constexpr int kCurvePoints = 128;
  // Rate from which braking at -u_max stops within distance_w (Q31.32 deg).
  int64_t braking_rate_w(int64_t distance_w) const;
  // Inverse: distance braking at -u_max takes from rate_w (Q31.32 deg/s, >= 0).
  int64_t braking_distance_w(int64_t rate_w) const;

  TrajectoryConfig config_{};
  int64_t rate_cap_w_ = 0;    // the configured cap
  int64_t move_cap_w_ = 0;    // this move's: <= rate_cap_w_
  std::array<int32_t, kCurvePoints> curve_distance_q16_{};  // increasing
  std::array<int32_t, kCurvePoints> curve_rate_q16_{};
  int curve_points_ = 0;
  int64_t position_w_ = 0;
  int64_t rate_w_ = 0;
  int64_t target_w_ = 0;
  Q16_16 drive_v_{};
  bool done_ = true;
};

}  // namespace aa::fw
