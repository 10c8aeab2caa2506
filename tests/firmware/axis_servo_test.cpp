// The axis servo with the default configuration of each axis, closed around
// the identified model of that axis in double precision:
//   theta'' = b u - a theta'   (load side, deg, V)
// stepped exactly over each 1 ms tick with the voltage held, and a quadrature
// encoder on the motor shaft: counts = floor(theta_motor / (360 / 65536)),
// theta_motor = theta_load x load_teeth / motor_teeth.
// Each tick: sense(counts) -> update(true) -> applied(volts clamped to +-7.2 V).
#include "aa/fw/axis_servo.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <string>

#include "aa/fw/config.hpp"

namespace aa::fw {
namespace {

constexpr double kSupplyV = 7.2;
constexpr double kTickS = 1e-3;
constexpr double kLsb = 1.0 / 65536.0;

double q(Q16_16 x) { return x.raw() / 65536.0; }
Q16_16 fx(double x) { return Q16_16::from_raw(static_cast<int32_t>(std::lround(x * 65536.0))); }

struct AxisData {
  const char* name;
  int index;      // into default_firmware_config().servo
  double a;       // 1/s
  double b;       // deg/s^2/V
  int motor_teeth;
  int load_teeth;
};

constexpr AxisData kHorizontal{"horizontal", 0, 0.46819, 2.0850, 50, 200};
constexpr AxisData kVertical{"vertical", 1, 1.29782, 1.4748, 100, 70};

ServoConfig config_of(const AxisData& axis) { return default_firmware_config().servo[axis.index]; }

// Load degrees per encoder count.
double count_deg(const AxisData& axis) { return 360.0 / 65536.0 * axis.motor_teeth / axis.load_teeth; }

// Shortest time to cover move_deg from rest at full |u| = V, not stopping:
// what no controller can beat for reaching a point.
double full_drive_s(const AxisData& axis, double move_deg, double volts) {
  const double top = axis.b * volts / axis.a;
  double lo = 0.0;
  double hi = 100.0;
  for (int i = 0; i < 200; ++i) {
    const double t = 0.5 * (lo + hi);
    const double x = top * (t - (1.0 - std::exp(-axis.a * t)) / axis.a);
    (x < move_deg ? lo : hi) = t;
  }
  return hi;
}

// Bang-bang rest-to-rest time of the model at |u| <= V.
double bang_bang_s(const AxisData& axis, double move_deg, double volts) {
  const double top = axis.b * volts / axis.a;
  const double s = std::sqrt(1.0 - std::exp(-axis.a * move_deg / top));
  return move_deg / top + 2.0 * std::log(1.0 + s) / axis.a;
}

struct Plant {
  double a = 0.0;
  double b = 0.0;
  double theta = 0.0;  // load deg
  double rate = 0.0;   // deg/s

  // Exact solution over dt with u held.
  void step(double u, double dt) {
    const double v_inf = b * u / a;
    const double decay = std::exp(-a * dt);
    theta += v_inf * dt + (rate - v_inf) * (1.0 - decay) / a;
    rate = v_inf + (rate - v_inf) * decay;
  }
};

// The servo closed around the plant.
struct Loop {
  AxisData axis;
  AxisServo servo;
  Plant plant;
  double last_applied_v = 0.0;
  long ticks = 0;

  explicit Loop(const AxisData& a, double start_deg = 0.0) : axis(a) {
    plant.a = a.a;
    plant.b = a.b;
    plant.theta = start_deg;
    EXPECT_EQ(servo.configure(config_of(a)), hal::Status::ok);
  }

  int64_t joint_counts() const {
    const double motor_deg = plant.theta * axis.load_teeth / axis.motor_teeth;
    return static_cast<int64_t>(std::floor(motor_deg / (360.0 / 65536.0)));
  }
  // The hardware counter: the joint counts modulo 2^32 (homed: counter zero = joint zero).
  int32_t raw_counts() const { return static_cast<int32_t>(static_cast<uint32_t>(static_cast<uint64_t>(joint_counts()))); }

  // One tick; returns the servo's output.
  Q16_16 tick(bool engaged = true) {
    servo.sense(raw_counts());
    const Q16_16 out = servo.update(engaged);
    const Q16_16 applied = std::clamp(out, fx(-kSupplyV), fx(kSupplyV));
    servo.applied(applied);
    last_applied_v = q(applied);
    plant.step(last_applied_v, kTickS);
    ++ticks;
    return out;
  }
};

struct MoveResult {
  bool reached = false;
  int ticks_to_in_position = 0;
  double settle_s = 0.0;        // time to within 0.05 deg, staying there
  double overshoot_deg = 0.0;   // past the target, in the direction of the move
  double max_abs_output_v = 0.0;
  double final_error_deg = 0.0; // true angle - target at in_position
};

MoveResult run_move(Loop& loop, double target_deg, int max_ticks = 20000) {
  MoveResult r;
  const double start = loop.plant.theta;
  const double dir = target_deg >= start ? 1.0 : -1.0;
  int last_outside = -1;
  EXPECT_EQ(loop.servo.move_to(fx(target_deg)), hal::Status::ok);
  for (int k = 0; k < max_ticks; ++k) {
    const Q16_16 out = loop.tick();
    r.max_abs_output_v = std::max(r.max_abs_output_v, std::abs(q(out)));
    const double e = loop.plant.theta - target_deg;
    r.overshoot_deg = std::max(r.overshoot_deg, dir * e);
    if (std::abs(e) > 0.05) last_outside = k;
    if (loop.servo.in_position()) {
      r.reached = true;
      r.ticks_to_in_position = k + 1;
      r.final_error_deg = e;
      break;
    }
  }
  r.settle_s = (last_outside + 1) * kTickS;
  return r;
}

class ServoAxis : public ::testing::TestWithParam<AxisData> {};

// ---- counts_to_deg -------------------------------------------------------------

TEST(CountsToDeg, IsTheCentreOfTheCount) {
  for (const AxisData& axis : {kHorizontal, kVertical}) {
    const EncoderScale scale = config_of(axis).encoder;
    EXPECT_EQ(scale.counts_per_motor_rev, 65536);
    EXPECT_EQ(scale.gear_motor_teeth, axis.motor_teeth);
    EXPECT_EQ(scale.gear_load_teeth, axis.load_teeth);
    const double step = count_deg(axis);
    for (int32_t counts : {0, 1, 2, 7, 100, 637, 3203, 32767, -1, -2, -100, -3204, -32768}) {
      const double want = (counts + 0.5) * step;
      EXPECT_NEAR(q(counts_to_deg(counts, scale)), want, 0.5 * kLsb + 1e-12) << axis.name << " " << counts;
    }
    // Zero counts is half a count, not zero; -1 is minus half a count.
    EXPECT_GT(counts_to_deg(0, scale), Q16_16{});
    EXPECT_LT(counts_to_deg(-1, scale), Q16_16{});
    // Symmetric: the count below zero mirrors the count above (ties away from zero).
    for (int32_t c = 0; c < 5000; c += 37) {
      EXPECT_EQ(counts_to_deg(-c - 1, scale), -counts_to_deg(c, scale)) << c;
    }
  }
}

TEST(CountsToDeg, Int32ExtremesSaturate) {
  for (const AxisData& axis : {kHorizontal, kVertical}) {
    const EncoderScale scale = config_of(axis).encoder;
    EXPECT_EQ(counts_to_deg(std::numeric_limits<int32_t>::max(), scale), Q16_16::max());
    EXPECT_EQ(counts_to_deg(std::numeric_limits<int32_t>::min(), scale), Q16_16::min());
    EXPECT_EQ(counts_to_deg(std::numeric_limits<int32_t>::max() - 1, scale), Q16_16::max());
    EXPECT_EQ(counts_to_deg(std::numeric_limits<int32_t>::min() + 1, scale), Q16_16::min());
  }
  // A scale that keeps the extremes in range (2^31 counts are 23040 deg):
  // exact to half an LSB, and still the centre of the count.
  const EncoderScale fine{65536, 1, 512};
  const double step = 360.0 / 65536.0 / 512.0;
  for (const int32_t c : {std::numeric_limits<int32_t>::max(), std::numeric_limits<int32_t>::min(),
                          std::numeric_limits<int32_t>::max() - 12345, std::numeric_limits<int32_t>::min() + 1}) {
    EXPECT_NEAR(q(counts_to_deg(c, fine)), (c + 0.5) * step, 0.5 * kLsb + 1e-9) << c;
  }
  EXPECT_EQ(counts_to_deg(std::numeric_limits<int32_t>::min(), fine),
            -counts_to_deg(std::numeric_limits<int32_t>::max(), fine));
}

TEST_P(ServoAxis, DefaultConfigIsTheDocumentedAxis) {
  const AxisData axis = GetParam();
  const ServoConfig c = config_of(axis);
  EXPECT_NEAR(q(c.trajectory.model.pole_a_per_s), axis.a, kLsb);
  EXPECT_NEAR(q(c.trajectory.model.gain_dps2_per_v), axis.b, kLsb);
  EXPECT_EQ(c.pid.output_max, fx(kSupplyV));
  EXPECT_EQ(c.pid.output_min, fx(-kSupplyV));
  AxisServo servo;
  EXPECT_EQ(servo.configure(c), hal::Status::ok);
  EXPECT_EQ(servo.state(), ServoState::idle);
}

// ---- Soft limit ------------------------------------------------------------------

TEST_P(ServoAxis, MoveBeyondTheSoftLimitIsRejectedAndChangesNothing) {
  const AxisData axis = GetParam();
  Loop loop(axis);
  for (int k = 0; k < 10; ++k) loop.tick();
  const Q16_16 limit = config_of(axis).soft_limit_deg;
  ASSERT_EQ(limit, Q16_16::from_int(44));
  for (const Q16_16 bad : {limit + Q16_16::from_raw(1), -limit - Q16_16::from_raw(1), fx(45.0), fx(-90.0), Q16_16::max(),
                           Q16_16::min()}) {
    EXPECT_EQ(loop.servo.move_to(bad), hal::Status::out_of_range) << q(bad);
    EXPECT_EQ(loop.servo.state(), ServoState::idle);
    EXPECT_EQ(loop.servo.target_deg(), Q16_16{});
    EXPECT_FALSE(loop.servo.wants_drive());
    EXPECT_EQ(loop.tick(), Q16_16{});
  }
  for (int k = 0; k < 100; ++k) ASSERT_EQ(loop.tick(), Q16_16{});
  EXPECT_EQ(loop.plant.theta, 0.0);  // never driven

  // In position somewhere: a rejected move keeps the state and the target.
  const MoveResult r = run_move(loop, 2.0);
  ASSERT_TRUE(r.reached);
  EXPECT_EQ(loop.servo.move_to(fx(44.5)), hal::Status::out_of_range);
  EXPECT_EQ(loop.servo.state(), ServoState::in_position);
  EXPECT_EQ(loop.servo.target_deg(), fx(2.0));
  EXPECT_EQ(loop.tick(), Q16_16{});
  // The limits themselves are allowed.
  EXPECT_EQ(loop.servo.move_to(limit), hal::Status::ok);
  EXPECT_EQ(loop.servo.move_to(-limit), hal::Status::ok);
  EXPECT_EQ(loop.servo.target_deg(), -limit);
}

// ---- A 5 deg move ------------------------------------------------------------------

TEST_P(ServoAxis, FiveDegreeMoveIsNearTheBangBangTimeWithoutOvershoot) {
  const AxisData axis = GetParam();
  for (const double sign : {1.0, -1.0}) {
    Loop loop(axis);
    for (int k = 0; k < 10; ++k) loop.tick();
    const double target = sign * 5.0;
    const MoveResult r = run_move(loop, target);
    ASSERT_TRUE(r.reached) << axis.name;
    const double bound = bang_bang_s(axis, 5.0, kSupplyV);
    const double ratio = r.settle_s / bound;
    std::cout << axis.name << " " << target << " deg: settle(0.05 deg) " << r.settle_s << " s, bang-bang(7.2 V) "
              << bound << " s, ratio " << ratio << ", in position after " << r.ticks_to_in_position * kTickS
              << " s, overshoot " << r.overshoot_deg << " deg, error at in_position " << r.final_error_deg
              << " deg, max |u| " << r.max_abs_output_v << " V\n";
    EXPECT_LE(std::abs(r.final_error_deg), 0.01);
    EXPECT_LT(r.overshoot_deg, 0.01 * 5.0);
    EXPECT_LE(ratio, 1.3);
    EXPECT_GE(r.settle_s, full_drive_s(axis, 5.0 - 0.05, kSupplyV));  // not faster than physics allows
    EXPECT_LE(r.max_abs_output_v, kSupplyV);
    // And it stays there.
    for (int k = 0; k < 1000; ++k) loop.tick();
    EXPECT_LE(std::abs(loop.plant.theta - target), 0.01);
    EXPECT_TRUE(loop.servo.in_position());
  }
}

// ---- In position ---------------------------------------------------------------

int sign_of(Q16_16 x) { return x > Q16_16{} ? 1 : (x < Q16_16{} ? -1 : 0); }

TEST_P(ServoAxis, InPositionTheDriveIsOffAndDoesNotHunt) {
  const AxisData axis = GetParam();
  Loop loop(axis);
  for (int k = 0; k < 10; ++k) loop.tick();
  const double target = 5.0;
  ASSERT_TRUE(run_move(loop, target).reached);
  // 2 s in position: exactly 0 V every tick, no sign changes.
  int sign_changes = 0;
  int last_sign = 0;
  int nonzero = 0;
  for (int k = 0; k < 2000; ++k) {
    const Q16_16 out = loop.tick();
    const int sg = sign_of(out);
    if (sg != 0) ++nonzero;
    if (sg != 0 && last_sign != 0 && sg != last_sign) ++sign_changes;
    if (sg != 0) last_sign = sg;
    ASSERT_TRUE(loop.servo.in_position()) << k;
    EXPECT_FALSE(loop.servo.wants_drive());
  }
  EXPECT_EQ(nonzero, 0);
  EXPECT_EQ(sign_changes, 0);
  EXPECT_LE(std::abs(loop.plant.theta - target), 0.01);

  // Nudged inside the deadband (0.03 deg) but out of the in-position window: stays off.
  loop.plant.theta += 0.02;
  for (int k = 0; k < 1000; ++k) {
    ASSERT_EQ(loop.tick(), Q16_16{}) << k;
    ASSERT_TRUE(loop.servo.in_position()) << k;
  }

  // Pushed out of the deadband: re-engages and comes back into the window.
  loop.plant.theta += 0.1;
  const double pushed = loop.plant.theta;
  bool drove = false;
  int first_drive_tick = -1;
  double overshoot = 0.0;
  int k = 0;
  for (; k < 5000; ++k) {
    if (loop.tick() != Q16_16{} && !drove) {
      drove = true;
      first_drive_tick = k;
    }
    overshoot = std::max(overshoot, target - loop.plant.theta);  // past the target, coming back down
    if (drove && loop.servo.in_position()) break;
  }
  ASSERT_TRUE(drove);
  EXPECT_LT(first_drive_tick, 100);  // the observer sees the push within a few time constants (1/30 s)
  ASSERT_TRUE(loop.servo.in_position());
  std::cout << axis.name << ": pushed " << pushed - target << " deg out, drive on after " << first_drive_tick + 1
            << " ticks, back in position after " << (k + 1) * kTickS
            << " s, error " << loop.plant.theta - target << " deg, overshoot " << overshoot << " deg\n";
  EXPECT_LE(std::abs(loop.plant.theta - target), 0.01);
  EXPECT_LT(overshoot, 0.01);
  EXPECT_EQ(loop.servo.target_deg(), fx(target));
}

// ---- Not engaged ------------------------------------------------------------------

TEST_P(ServoAxis, NotEngagedGivesZeroAndHoldsTheReference) {
  const AxisData axis = GetParam();
  const ServoConfig config = config_of(axis);
  Loop loop(axis, 1.0);
  for (int k = 0; k < 10; ++k) loop.tick();
  ASSERT_EQ(loop.servo.move_to(fx(6.0)), hal::Status::ok);
  ASSERT_EQ(loop.tick(false), Q16_16{});
  const Q16_16 start_reference = loop.servo.terms().reference_deg;
  EXPECT_LE(std::abs(q(start_reference) - loop.plant.theta), count_deg(axis));  // move_to started it at the joint
  for (int k = 0; k < 500; ++k) {
    ASSERT_EQ(loop.tick(false), Q16_16{}) << k;
    ASSERT_EQ(loop.servo.terms().reference_deg, start_reference) << k;
    ASSERT_EQ(loop.servo.state(), ServoState::moving);
  }
  EXPECT_NEAR(loop.plant.theta, 1.0, 1e-12);  // never driven
  // Engaged: the reference starts at the joint, the output is the feed-forward
  // (the model's first step) and a P term of at most a count or so.
  const Q16_16 out = loop.tick(true);
  const ServoTerms& t = loop.servo.terms();
  const double small_p = q(config.pid.gain) * 2.0 * count_deg(axis);
  std::cout << axis.name << ": first engaged tick from rest: out " << q(out) << " V, feed-forward "
            << q(t.feed_forward_v) << " V, p " << q(t.p_v) << " V\n";
  EXPECT_EQ(t.error_deg, Q16_16{});  // reference == the observed angle of this tick
  EXPECT_LE(std::abs(q(t.reference_deg) - loop.plant.theta), 2.0 * count_deg(axis));
  EXPECT_LE(std::abs(q(out)), std::abs(q(t.feed_forward_v)) + small_p);
  EXPECT_LE(std::abs(q(out)), q(config.trajectory.u_max_v) + small_p);
  const MoveResult r = run_move(loop, 6.0);
  EXPECT_TRUE(r.reached);
  EXPECT_LE(std::abs(r.final_error_deg), 0.01);
}

TEST_P(ServoAxis, DisengagedMidMoveRestartsFromTheJoint) {
  const AxisData axis = GetParam();
  const ServoConfig config = config_of(axis);
  Loop loop(axis);
  for (int k = 0; k < 10; ++k) loop.tick();
  const double target = 8.0;
  ASSERT_EQ(loop.servo.move_to(fx(target)), hal::Status::ok);
  for (int k = 0; k < 400; ++k) loop.tick(true);
  Q16_16 reference_at_release{};
  for (int k = 0; k < 300; ++k) {
    ASSERT_EQ(loop.tick(false), Q16_16{});
    if (k == 0) reference_at_release = loop.servo.terms().reference_deg;
    ASSERT_EQ(loop.servo.terms().reference_deg, reference_at_release);
  }
  const double coasting_rate = loop.plant.rate;
  const double theta_before = loop.plant.theta;
  ASSERT_GT(coasting_rate, 0.5);  // still moving
  const Q16_16 out = loop.tick(true);
  const ServoTerms& t = loop.servo.terms();
  const double small_p = q(config.pid.gain) * 2.0 * count_deg(axis);
  std::cout << axis.name << ": re-engaged coasting at " << coasting_rate << " deg/s: out " << q(out)
            << " V, feed-forward " << q(t.feed_forward_v) << " V, p " << q(t.p_v) << " V, reference "
            << q(t.reference_deg) << " deg, error " << q(t.error_deg) << " deg\n";
  EXPECT_EQ(t.error_deg, Q16_16{});  // reference == the observed angle of this tick
  EXPECT_LE(std::abs(q(t.reference_deg) - theta_before), 2.0 * count_deg(axis));
  EXPECT_LE(std::abs(q(out)), std::abs(q(t.feed_forward_v)) + small_p);
  double max_theta = loop.plant.theta;
  bool reached = false;
  for (int k = 0; k < 20000 && !reached; ++k) {
    loop.tick(true);
    max_theta = std::max(max_theta, loop.plant.theta);
    reached = loop.servo.in_position();
  }
  ASSERT_TRUE(reached);
  std::cout << axis.name << ": after re-engaging mid-move, overshoot " << max_theta - target << " deg\n";
  EXPECT_LE(std::abs(loop.plant.theta - target), 0.01);
  EXPECT_LT(max_theta - target, 0.05);  // no real overshoot although it restarted from rest at speed
}

// ---- Stop --------------------------------------------------------------------------

TEST_P(ServoAxis, StopBrakesAlongTheReferenceAndHoldsThere) {
  const AxisData axis = GetParam();
  Loop loop(axis);
  for (int k = 0; k < 10; ++k) loop.tick();
  const double target = 10.0;
  ASSERT_EQ(loop.servo.move_to(fx(target)), hal::Status::ok);
  const int stop_tick = static_cast<int>(0.4 * bang_bang_s(axis, target, 6.5) / kTickS);
  for (int k = 0; k < stop_tick; ++k) loop.tick();
  const double theta_at_stop = loop.plant.theta;
  loop.servo.stop();
  const double stop_target = q(loop.servo.target_deg());
  EXPECT_EQ(loop.servo.state(), ServoState::moving);
  EXPECT_GT(stop_target, theta_at_stop);
  EXPECT_LT(stop_target, target - 0.5);
  double peak = loop.plant.theta;
  double min_after_peak = 1e9;
  double max_abs_v = 0.0;
  bool reached = false;
  int k = 0;
  for (; k < 20000 && !reached; ++k) {
    max_abs_v = std::max(max_abs_v, std::abs(q(loop.tick())));
    if (loop.plant.theta > peak) {
      peak = loop.plant.theta;
      min_after_peak = peak;
    }
    min_after_peak = std::min(min_after_peak, loop.plant.theta);
    reached = loop.servo.in_position();
  }
  ASSERT_TRUE(reached);
  std::cout << axis.name << ": stop at " << theta_at_stop << " deg -> stop target " << stop_target << " deg, peak "
            << peak << ", lowest after peak " << min_after_peak << ", in position after " << k * kTickS << " s at "
            << loop.plant.theta << "\n";
  EXPECT_LT(peak, target);                         // short of the original target
  EXPECT_LE(peak, stop_target + 0.02);             // braked onto the stop point
  EXPECT_GE(min_after_peak, stop_target - 0.01);   // no reversal past it
  EXPECT_LE(std::abs(loop.plant.theta - stop_target), 0.01);
  EXPECT_LE(max_abs_v, kSupplyV);
  EXPECT_EQ(q(loop.servo.target_deg()), stop_target);
  // stop() in position or idle: idle, drive off.
  loop.servo.stop();
  EXPECT_EQ(loop.servo.state(), ServoState::idle);
  EXPECT_EQ(loop.tick(), Q16_16{});
}

// ---- Gains -----------------------------------------------------------------------------

// Found by scenario_fuzz ([motors.v] dl_nms = 8): a plant with its own pole
// beyond 2 zeta wn (here 20 1/s against 14.4) got a negative Td, and the
// servo refused the configuration. It gets no derivative action instead.
TEST(ServoPidFor, OverDampedPlantGetsNoDerivativeAndIsAccepted) {
  ServoConfig config = default_firmware_config().servo[1];
  config.trajectory.model.pole_a_per_s = fx(20.0);
  config.pid = servo_pid_for(config.trajectory.model, 8000, 900, 1000, fx(kSupplyV));
  EXPECT_EQ(config.pid.derivative_time_us, 0);
  EXPECT_GT(config.pid.gain, Q16_16{});
  AxisServo servo;
  EXPECT_EQ(servo.configure(config), hal::Status::ok);
}

TEST_P(ServoAxis, SetPidIsBumplessAndKeepsWorking) {
  const AxisData axis = GetParam();
  const ServoConfig config = config_of(axis);
  const PidConfig softer = servo_pid_for(config.trajectory.model, 5000, 1000, 2000, fx(kSupplyV));
  const PidConfig stiffer = servo_pid_for(config.trajectory.model, 12000, 800, 4000, fx(kSupplyV));
  // Change at several points of a 5 deg move: accelerating, decelerating, settling.
  for (const PidConfig& next : {softer, stiffer}) {
    for (const int change_tick : {300, 900, 1300}) {
      Loop a(axis);
      Loop b(axis);
      for (int k = 0; k < 10; ++k) {
        a.tick();
        b.tick();
      }
      ASSERT_EQ(a.servo.move_to(fx(5.0)), hal::Status::ok);
      ASSERT_EQ(b.servo.move_to(fx(5.0)), hal::Status::ok);
      for (int k = 0; k < change_tick; ++k) {
        ASSERT_EQ(a.tick(), b.tick());
      }
      ASSERT_EQ(b.servo.set_pid(next), hal::Status::ok);
      EXPECT_EQ(b.servo.config().pid.gain, next.gain);
      const Q16_16 out_a = a.tick();
      const Q16_16 out_b = b.tick();
      std::cout << axis.name << ": set_pid K " << q(next.gain) << " at tick " << change_tick << ": output " << q(out_b)
                << " V vs " << q(out_a) << " V unchanged\n";
      EXPECT_LE(std::abs(q(out_b) - q(out_a)), 0.1) << change_tick;
      const MoveResult r = run_move(b, 5.0);
      EXPECT_TRUE(r.reached);
      EXPECT_LE(std::abs(r.final_error_deg), 0.01);
      EXPECT_LT(r.overshoot_deg, 0.05);
    }
  }
}

TEST_P(ServoAxis, SetPidRejectsABadConfigAndChangesNothing) {
  const AxisData axis = GetParam();
  Loop loop(axis);
  const PidConfig before = loop.servo.config().pid;
  PidConfig bad = before;
  bad.gain = Q16_16::from_int(1);
  bad.sample_period_us = 0;
  EXPECT_EQ(loop.servo.set_pid(bad), hal::Status::out_of_range);
  bad = before;
  bad.gain = Q16_16::from_int(1);
  bad.derivative_time_us = -1;
  EXPECT_EQ(loop.servo.set_pid(bad), hal::Status::out_of_range);
  bad = before;
  bad.gain = Q16_16::from_int(1);
  bad.output_min = Q16_16::from_int(1);
  bad.output_max = Q16_16::from_int(-1);
  EXPECT_EQ(loop.servo.set_pid(bad), hal::Status::out_of_range);
  EXPECT_EQ(loop.servo.config().pid.gain, before.gain);
  EXPECT_EQ(loop.servo.config().pid.derivative_time_us, before.derivative_time_us);
  for (int k = 0; k < 10; ++k) loop.tick();
  const MoveResult r = run_move(loop, 3.0);
  EXPECT_TRUE(r.reached);
  EXPECT_LE(std::abs(r.final_error_deg), 0.01);
}

// ---- Encoder counter ---------------------------------------------------------------------

// Through the joint zero the 32-bit counter wraps (0 -> 0xFFFFFFFF): the
// servo's encoder angle follows the counts seamlessly, both ways.
TEST_P(ServoAxis, CounterWrapThroughZeroIsSeamless) {
  const AxisData axis = GetParam();
  const ServoConfig config = config_of(axis);
  for (const double start : {2.0, -2.0}) {
    Loop loop(axis, start);
    for (int k = 0; k < 10; ++k) loop.tick();
    ASSERT_EQ(loop.servo.move_to(fx(-start)), hal::Status::ok);
    double max_step = 0.0;
    double previous = q(loop.servo.encoder_angle_deg());
    bool crossed = false;
    for (int k = 0; k < 20000 && !loop.servo.in_position(); ++k) {
      const int64_t counts = loop.joint_counts();  // what this tick senses
      loop.tick();
      crossed = crossed || (start > 0 ? counts < 0 : counts >= 0);
      ASSERT_EQ(loop.servo.encoder_angle_deg(), counts_to_deg(static_cast<int32_t>(counts), config.encoder)) << k;
      max_step = std::max(max_step, std::abs(q(loop.servo.encoder_angle_deg()) - previous));
      previous = q(loop.servo.encoder_angle_deg());
    }
    EXPECT_TRUE(crossed);
    EXPECT_TRUE(loop.servo.in_position());
    EXPECT_LE(std::abs(loop.plant.theta + start), 0.01);
    EXPECT_LT(max_step, 0.05);  // a few counts per tick at most
  }
}

// The raw counter crossing +2^31 (INT32_MAX -> INT32_MIN) is a step of one
// count up, not 2^32 down. The servo's first reading is the joint's absolute
// position (counter zero = joint zero), so a reading near INT32_MAX is a
// joint 2^31 counts from zero: with the default scales that is beyond the
// Q16.16 range, so this uses a fine scale (2^31 counts = 23040 deg) to see
// the angle. Past INT32_MAX the position saturates (it cannot be
// represented), and never jumps to the negative end.
TEST(AxisServoCounter, CrossingInt32MaxStepsUpAndSaturatesWithoutJump) {
  ServoConfig config = config_of(kHorizontal);
  config.encoder = {65536, 1, 512};
  config.soft_limit_deg = Q16_16::max();
  AxisServo servo;
  ASSERT_EQ(servo.configure(config), hal::Status::ok);
  constexpr int32_t kMax = std::numeric_limits<int32_t>::max();
  uint32_t raw = static_cast<uint32_t>(kMax) - 1000;
  servo.sense(static_cast<int32_t>(raw));
  EXPECT_EQ(servo.encoder_angle_deg(), counts_to_deg(kMax - 1000, config.encoder));
  Q16_16 previous = servo.encoder_angle_deg();
  for (int k = 0; k < 300; ++k) {  // +7 counts a tick: crosses the wrap after 143 ticks
    raw += 7;
    servo.sense(static_cast<int32_t>(raw));
    servo.update(false);
    servo.applied(Q16_16{});
    const int64_t position = std::min<int64_t>(int64_t{kMax} - 1000 + 7 * (k + 1), kMax);
    ASSERT_EQ(servo.encoder_angle_deg(), counts_to_deg(static_cast<int32_t>(position), config.encoder)) << k;
    ASSERT_GE(servo.encoder_angle_deg(), previous) << k;
    previous = servo.encoder_angle_deg();
  }
  EXPECT_LT(static_cast<int32_t>(raw), 0);  // the raw counter did wrap
  EXPECT_EQ(servo.encoder_angle_deg(), counts_to_deg(kMax, config.encoder));
  // Back down: every step of 7 counts is seen, from the saturated position.
  for (int k = 0; k < 300; ++k) {
    raw -= 7;
    servo.sense(static_cast<int32_t>(raw));
    ASSERT_EQ(servo.encoder_angle_deg(), counts_to_deg(kMax - 7 * (k + 1), config.encoder)) << k;
  }
}

// The largest jumps a reading can make either way (2^31 - 1 counts, e.g. a
// glitch) are taken at face value without overflow, and undone exactly.
TEST(AxisServoCounter, LargestJumpsAreWrapSafe) {
  const ServoConfig config = config_of(kVertical);
  AxisServo servo;
  ASSERT_EQ(servo.configure(config), hal::Status::ok);
  constexpr int32_t kMax = std::numeric_limits<int32_t>::max();
  servo.sense(-100);
  EXPECT_EQ(servo.encoder_angle_deg(), counts_to_deg(-100, config.encoder));
  servo.sense(kMax - 100);  // +(2^31 - 1)
  EXPECT_EQ(servo.encoder_angle_deg(), counts_to_deg(kMax - 100, config.encoder));
  servo.sense(-100);  // -(2^31 - 1)
  EXPECT_EQ(servo.encoder_angle_deg(), counts_to_deg(-100, config.encoder));
  servo.sense(kMax - 200);  // -100 + (2^31 - 100) - ... : +(2^31 - 100)
  EXPECT_EQ(servo.encoder_angle_deg(), counts_to_deg(kMax - 200, config.encoder));
  servo.sense(std::numeric_limits<int32_t>::min() + 50);  // +251 across the wrap: saturates at INT32_MAX
  EXPECT_EQ(servo.encoder_angle_deg(), Q16_16::max());
}

// The observer's prediction as the Cortex-M4 image computes it every tick:
// the portable helpers (no 128-bit type, compares for the saturation).
struct WideState {
  int64_t angle_w;
  int64_t rate_w;
};
int64_t image_add64(int64_t a, int64_t b) {
  if (b > 0 && a > kInt64Max - b) return kInt64Max;
  if (b < 0 && a < kInt64Min - b) return kInt64Min;
  return a + b;
}
int64_t image_sub64(int64_t a, int64_t b) {
  if (b < 0 && a > kInt64Max + b) return kInt64Max;
  if (b > 0 && a < kInt64Min + b) return kInt64Min;
  return a - b;
}
WideState image_prediction(const ServoConfig& config, WideState s, Q16_16 volts) {
  const AxisModel& m = config.trajectory.model;
  const auto hz = static_cast<int64_t>(config.trajectory.tick_hz);
  const int64_t accel_w = image_sub64(int64_t{volts.raw()} * m.gain_dps2_per_v.raw(),
                                      sat_mul_wide_portable<16>(s.rate_w, m.pole_a_per_s.raw()));
  return {image_add64(s.angle_w, sat_div_shifted(s.rate_w, hz, 0)), image_add64(s.rate_w, sat_div_shifted(accel_w, hz, 0))};
}

// The host keeps applied()'s last prediction while its voltage and rate
// repeat (issue 14; AA_FW_HOST_ARITHMETIC): tick for tick the same observer
// state as the image's arithmetic, through rest, drive, readings that move
// the rate, a new model with the same inputs (configure(), which must forget
// the kept steps) and new gains.
TEST(AxisServo, TheHostsKeptPredictionIsTheImagesArithmetic) {
  ServoConfig config = config_of(kVertical);
  AxisServo servo;
  ASSERT_EQ(servo.configure(config), hal::Status::ok);
  servo.sense(1000);
  int repeated = 0;
  Q16_16 last_volts{};
  int64_t last_rate = -1;
  int32_t counts = 1000;
  for (int k = 0; k < 60000; ++k) {
    if (k == 40000) {
      // Driven at 2 V for 30 s: the rate has settled where its step rounds
      // to 0, the same inputs as the last tick; the other axis's model
      // takes it elsewhere.
      config = config_of(kHorizontal);
      ASSERT_EQ(servo.configure(config), hal::Status::ok);
    }
    if (k == 50000) {
      PidConfig pid = config.pid;
      pid.gain = pid.gain + fx(0.5);
      ASSERT_EQ(servo.set_pid(pid), hal::Status::ok);
      config.pid = pid;
    }
    if (k >= 5000 && k < 6000 && k % 7 == 0) servo.sense(counts += 3);  // readings move the state
    const Q16_16 volts = k < 1000 ? Q16_16{} : k < 2000 ? fx(-7.2) : k < 5000 ? Q16_16{} : k < 10000 ? fx(0.3)
                         : k < 45000 ? fx(2.0) : Q16_16{};
    const WideState before{servo.observed_angle_w(), servo.observed_rate_w()};
    if (volts == last_volts && before.rate_w == last_rate) ++repeated;
    last_volts = volts;
    last_rate = before.rate_w;
    const WideState expected = image_prediction(config, before, volts);
    servo.applied(volts);
    ASSERT_EQ(servo.observed_angle_w(), expected.angle_w) << k;
    ASSERT_EQ(servo.observed_rate_w(), expected.rate_w) << k;
    if (k == 39999) {
      EXPECT_EQ(expected.rate_w, before.rate_w);    // settled
      EXPECT_NE(expected.angle_w, before.angle_w);  // and moving
    }
  }
  EXPECT_GT(repeated, 5000);  // the kept steps were used, not only computed
}

INSTANTIATE_TEST_SUITE_P(Axes, ServoAxis, ::testing::Values(kHorizontal, kVertical),
                         [](const ::testing::TestParamInfo<AxisData>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace aa::fw
