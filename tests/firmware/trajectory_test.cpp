// The reference generator: rest to rest on the target, no overshoot, within a
// few ticks of the model's bang-bang time, feed-forward that is the model's input.
#include "aa/fw/trajectory.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

namespace aa::fw {
namespace {

constexpr double kA = 0.46819;  // horizontal axis of the default plant
constexpr double kB = 2.0850;   // deg/s^2 per V at the load
constexpr double kU = 6.5;      // V

double q(Q16_16 x) { return x.raw() / 65536.0; }
Q16_16 fx(double x) { return Q16_16::from_raw(static_cast<int32_t>(std::lround(x * 65536.0))); }

TrajectoryConfig config(double rate_limit_dps = 0.0) {
  TrajectoryConfig c;
  c.model.pole_a_per_s = fx(kA);
  c.model.gain_dps2_per_v = fx(kB);
  c.u_max_v = fx(kU);
  c.rate_limit_dps = fx(rate_limit_dps);
  c.tick_hz = 1000;
  return c;
}

// Bang-bang rest-to-rest time of theta'' = b u - a theta', |u| <= U.
double bang_bang_s(double move_deg) {
  const double top_rate = kB * kU / kA;
  const double s = std::sqrt(1.0 - std::exp(-kA * move_deg / top_rate));
  return move_deg / top_rate + 2.0 * std::log(1.0 + s) / kA;
}

struct RunStats {
  int ticks = 0;
  double max_position_deg = -1e9;
  double min_position_deg = 1e9;
  double max_drive_v = 0.0;
  double model_error_deg = 0.0;  // the reference against the model driven by its own feed-forward
};

RunStats run_to_done(Trajectory& t, int max_ticks) {
  RunStats run;
  double model_p = q(t.position_deg());
  double model_v = q(t.rate_dps());
  while (!t.done() && run.ticks < max_ticks) {
    t.update();
    ++run.ticks;
    // The same discrete model, in double, driven by the reported feed-forward.
    model_v += 1e-3 * (kB * q(t.drive_v()) - kA * model_v);
    model_p += 1e-3 * model_v;
    if (!t.done()) run.model_error_deg = std::max(run.model_error_deg, std::abs(model_p - q(t.position_deg())));
    run.max_position_deg = std::max(run.max_position_deg, q(t.position_deg()));
    run.min_position_deg = std::min(run.min_position_deg, q(t.position_deg()));
    run.max_drive_v = std::max(run.max_drive_v, std::abs(q(t.drive_v())));
  }
  return run;
}

TEST(Trajectory, RejectsBadConfig) {
  Trajectory t;
  auto c = config();
  c.model.pole_a_per_s = Q16_16{};
  EXPECT_EQ(t.configure(c), hal::Status::out_of_range);
  c = config();
  c.tick_hz = 10;
  EXPECT_EQ(t.configure(c), hal::Status::out_of_range);
  EXPECT_EQ(t.configure(config()), hal::Status::ok);
}

class TrajectoryMove : public ::testing::TestWithParam<double> {};

TEST_P(TrajectoryMove, ArrivesExactlyWithoutOvershootNearTheBangBangTime) {
  const double move_deg = GetParam();
  Trajectory t;
  ASSERT_EQ(t.configure(config()), hal::Status::ok);
  t.reset(fx(1.0));
  t.set_target(fx(1.0 + move_deg));
  const RunStats run = run_to_done(t, 20000);
  ASSERT_TRUE(t.done());
  EXPECT_EQ(t.position_deg(), fx(1.0 + move_deg));
  EXPECT_EQ(t.rate_dps(), Q16_16{});
  EXPECT_LE(run.max_position_deg, 1.0 + move_deg + 1e-4);  // never past the target (but for table rounding)
  EXPECT_GE(run.min_position_deg, 1.0 - 1e-4);             // never backwards
  EXPECT_LE(run.max_drive_v, kU + 1e-4);
  const double optimal_s = bang_bang_s(move_deg);
  EXPECT_GE(run.ticks * 1e-3, optimal_s - 0.003) << "faster than physics?";
  EXPECT_LE(run.ticks * 1e-3, optimal_s * 1.01 + 0.01) << "optimal " << optimal_s;
  EXPECT_LT(run.model_error_deg, 1e-3);  // feed-forward reproduces the reference
}

INSTANTIATE_TEST_SUITE_P(Moves, TrajectoryMove, ::testing::Values(0.01, 0.5, 2.0, 10.0, 45.0));

TEST(Trajectory, NegativeMoveMirrorsPositive) {
  Trajectory up;
  Trajectory down;
  ASSERT_EQ(up.configure(config()), hal::Status::ok);
  ASSERT_EQ(down.configure(config()), hal::Status::ok);
  up.set_target(fx(7.0));
  down.set_target(fx(-7.0));
  const RunStats a = run_to_done(up, 20000);
  const RunStats b = run_to_done(down, 20000);
  EXPECT_NEAR(a.ticks, b.ticks, 1);
  EXPECT_EQ(down.position_deg(), fx(-7.0));
}

TEST(Trajectory, RateLimitCapsCruise) {
  Trajectory t;
  ASSERT_EQ(t.configure(config(5.0)), hal::Status::ok);
  t.set_target(fx(20.0));
  double max_rate = 0.0;
  while (!t.done()) {
    t.update();
    max_rate = std::max(max_rate, q(t.rate_dps()));
  }
  EXPECT_LE(max_rate, 5.0 + 1e-3);
  EXPECT_GT(max_rate, 4.9);
}

TEST(Trajectory, RetargetMidMoveIsSmoothAndStopBrakesToTheNearestPoint) {
  Trajectory t;
  ASSERT_EQ(t.configure(config()), hal::Status::ok);
  t.set_target(fx(20.0));
  for (int i = 0; i < 1000; ++i) t.update();
  const double rate_before = q(t.rate_dps());
  t.set_target(fx(-5.0));  // reverse: must brake first, rate continuous
  t.update();
  EXPECT_NEAR(q(t.rate_dps()), rate_before, kB * kU * 2e-3 + kA * rate_before * 2e-3);
  run_to_done(t, 20000);
  EXPECT_EQ(t.position_deg(), fx(-5.0));

  t.set_target(fx(10.0));
  for (int i = 0; i < 800; ++i) t.update();
  const double at_stop = q(t.position_deg());
  const double stop_target = q(t.stop());
  EXPECT_GT(stop_target, at_stop);
  const RunStats run = run_to_done(t, 20000);
  EXPECT_NEAR(q(t.position_deg()), stop_target, 1e-4);
  EXPECT_LE(run.max_position_deg, stop_target + 1e-4);
  EXPECT_LT(run.ticks, 2500);  // braked, did not cruise on
}

}  // namespace
}  // namespace aa::fw

namespace aa::fw {
namespace {

// A sweep slowed to the RSL reading's rate: this move cruises at its own cap,
// the next one (no cap given) at the configured one again.
TEST(Trajectory, APerMoveRateLimitCapsThatMoveOnly) {
  Trajectory t;
  ASSERT_EQ(t.configure(config()), hal::Status::ok);
  t.set_target(fx(2.0), fx(0.5));
  double top_dps = 0.0;
  while (!t.done()) {
    t.update();
    top_dps = std::max(top_dps, q(t.rate_dps()));
  }
  EXPECT_NEAR(top_dps, 0.5, 0.001);
  EXPECT_EQ(t.position_deg(), fx(2.0));
  t.set_target(fx(12.0));
  top_dps = 0.0;
  while (!t.done()) {
    t.update();
    top_dps = std::max(top_dps, q(t.rate_dps()));
  }
  EXPECT_GT(top_dps, 10.0);
}

}  // namespace
}  // namespace aa::fw

namespace aa::fw {
namespace {

// The curve's constant tables: e^(s_j) - 1 = 2^(j / 128) - 1 for every point.
TEST(BrakingCurve, PointsAreOnTheExp2Grid) {
  BrakingCurve curve;
  const AxisModel model{fx(kA), fx(kB)};
  curve.configure(model, fx(kU), 1000);
  const double top = q(curve.top_rate_dps());
  EXPECT_NEAR(top, kB * kU / kA, 1e-3);  // a, b and u in Q16.16
  for (int j = 0; j <= BrakingCurve::kLastPoint; ++j) {
    const double rate = curve.point_rate_q16(j) / 65536.0;
    EXPECT_NEAR(rate, top * (std::exp2(j / 128.0) - 1.0), 2e-5) << j;
  }
}

// Each point is the discrete law's own: braking forward from the point's rate
// at -u, tick by tick (v' = v (1 - a h) - b u h), the travel until rest, the
// tick at the point's rate included, is the point's distance (within the
// last, partial tick's travel: the points lie between whole ticks).
double law_travel_deg(double rate_dps, double a, double b, double u) {
  double travel = 0.0;
  while (rate_dps > 0.0) {
    travel += rate_dps * 1e-3;
    rate_dps = rate_dps * (1.0 - a * 1e-3) - b * u * 1e-3;
  }
  return travel;
}

TEST(BrakingCurve, PointsAreTheDiscreteBrakingLaw) {
  for (const auto& [a, b, u] : {std::array{kA, kB, kU}, std::array{1.29782, 1.4748, 7.2}, std::array{20.0, 30.0, 7.2},
                                std::array{900.0, 3000.0, 7.2}}) {
    BrakingCurve curve;
    curve.configure(AxisModel{fx(a), fx(b)}, fx(u), 1000);
    int32_t last_distance = 0;
    for (int j = 1; j <= BrakingCurve::kLastPoint; ++j) {
      const double rate = curve.point_rate_q16(j) / 65536.0;
      const double distance = curve.point_distance_q16(j) / 65536.0;
      EXPECT_NEAR(distance, law_travel_deg(rate, a, b, u), b * u * 1e-6 + 1e-4) << "a " << a << " point " << j;
      EXPECT_GT(curve.point_distance_q16(j), last_distance) << "a " << a << " point " << j;  // increasing
      last_distance = curve.point_distance_q16(j);
    }
  }
}

// Between the points: rate_q16 and distance_q16 are inverses of each other,
// and rate_q16 never promises more than the law can brake from.
TEST(BrakingCurve, RateAndDistanceAreInverseAndNeverAboveTheLaw) {
  BrakingCurve curve;
  curve.configure(AxisModel{fx(kA), fx(kB)}, fx(kU), 1000);
  const int32_t end = curve.point_distance_q16(BrakingCurve::kLastPoint);
  EXPECT_EQ(curve.rate_q16(end), curve.top_rate_dps().raw());
  EXPECT_EQ(curve.rate_q16(0), 0);
  EXPECT_EQ(curve.distance_q16(curve.top_rate_dps().raw() + 100), end);
  for (int32_t d = 1; d < end; d = d + 1 + d / 7) {
    const int32_t v = curve.rate_q16(d);
    ASSERT_GE(v, 0);
    EXPECT_LE(curve.rate_q16(d - 1), v);  // monotonic
    EXPECT_NEAR(curve.distance_q16(v), d, 2 + d / 2000) << d;
    // The law from v stops within d (but for a partial tick and rounding).
    if (d > curve.point_distance_q16(1)) {
      EXPECT_LE(law_travel_deg(v / 65536.0, kA, kB, kU), d / 65536.0 + 2e-5) << d;
    }
  }
}

// What the tabulated curve took, it takes: a pole at or beyond the tick rate
// too (no discrete braking law there: g as at a h = 63/64), with a curve
// that still rises (but for one LSB of rounding: V / a is 142 LSB here).
TEST(BrakingCurve, AcceptsWhatTheTableDidAPoleBeyondTheTickRateToo) {
  EXPECT_TRUE(BrakingCurve::accepts(AxisModel{fx(kA), fx(kB)}, fx(kU), 1000));
  EXPECT_TRUE(BrakingCurve::accepts(AxisModel{fx(900.0), fx(kB)}, fx(kU), 1000));  // a heavily damped axis
  EXPECT_TRUE(BrakingCurve::accepts(AxisModel{fx(3000.0), fx(kB)}, fx(kU), 1000));
  BrakingCurve curve;
  curve.configure(AxisModel{fx(3000.0), fx(3000.0)}, fx(kU), 1000);
  for (int j = 1; j <= BrakingCurve::kLastPoint; ++j) {
    EXPECT_GE(curve.point_distance_q16(j), curve.point_distance_q16(j - 1) - 1) << j;
    EXPECT_GE(curve.point_rate_q16(j), curve.point_rate_q16(j - 1)) << j;
  }
  EXPECT_FALSE(BrakingCurve::accepts(AxisModel{fx(kA), fx(kB)}, Q16_16{}, 1000));
  EXPECT_FALSE(BrakingCurve::accepts(AxisModel{fx(kA), fx(kB)}, fx(kU), 99));
}

}  // namespace
}  // namespace aa::fw
