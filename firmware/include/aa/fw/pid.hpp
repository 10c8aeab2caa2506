#pragma once
// Fixed-step discrete PID controllers (integer only).
//
// Pid          the controller for the servo: Astrom & Murray, Feedback Systems,
//              section 10.5 (setpoint weighting, filtered derivative on the
//              measurement, anti-windup, bumpless transfer).
// VelocityPid  the plain parallel P+I+D law in CMSIS-DSP's velocity form
//              (arm_pid_q31 / arm_pid_q15), for cross-checks against CMSIS.
#include <algorithm>
#include <cstdint>

#include "aa/fw/fixed_point.hpp"
#include "aa/hal/status.hpp"

namespace aa::fw {

// Units: the controller maps an input unit (setpoint and measurement, e.g.
// encoder counts) to an output unit (e.g. motor duty); both are Q16.16. Times
// are integer microseconds.
struct PidConfig {
  Q16_16 gain{};                                 // K, output units per input unit
  Q16_16 setpoint_weight = Q16_16::from_int(1);  // b, dimensionless (usually 0..1)
  int32_t sample_period_us = 0;                  // h, > 0: the fixed step of step()
  int32_t integral_time_us = 0;                  // Ti, >= 0; 0 = no integral action
  int32_t derivative_time_us = 0;                // Td, >= 0; 0 = no derivative action
  int32_t derivative_filter_time_us = 0;         // Tf = Td / N, >= 0; 0 = unfiltered
  int32_t tracking_time_us = 0;                  // Tt, >= 0; 0 = no back-calculation
  Q16_16 output_min = Q16_16::min();             // umin <= umax
  Q16_16 output_max = Q16_16::max();
};

// Derived per-step coefficients, each exact-rounded from the configuration at
// configure() time (|error| <= 0.5 LSB of its format), so step() only does
// multiply-adds. Wide coefficients keep relative precision for small values.
struct PidCoefficients {
  Q1_31 ad{};          // Tf / (Tf + h), in [0, 1)
  int64_t bd_q32 = 0;  // K Td / (Tf + h), Q31.32, output units per input unit
  int64_t bi_q32 = 0;  // K h / Ti, Q31.32 (0 when Ti == 0)
  Q1_31 br{};          // h / Tt, capped at 1 - 2^-31 (0 when Tt == 0 or Ti == 0)
};

enum class PidMode : uint8_t { automatic, manual };

// Per step (r setpoint, y measurement, ff feed-forward, all Q16.16):
//   P = K (b r - y)
//   D = ad D - bd (y - y_old)
//   v = P + I + D + ff
//   automatic: u = sat(v, umin, umax);  I += bi (r - y) + br (u - v)
//   manual:    u = sat(u_manual, umin, umax);  I = u - P - D - ff
//   I = sat(I, umin, umax)
// The first step after reset() takes y_old = y (no derivative kick at start).
//
// Fixed point: P, I, D and v are wide (Q31.32); only u is rounded to Q16.16.
// Each product is exact-rounded in the wide format (2^-33, i.e. 2^-17 LSB of
// Q16.16) and the sums are exact. Against the same law evaluated exactly with
// the same coefficients, after n steps:
//   |u - u_exact| <= 0.5 LSB (output rounding) + 2^-17 LSB (P)
//                  + n 2^-16 LSB (I: two roundings per step)
//                  + 2^-16 (1 + Tf/h) LSB (D: two roundings, decaying by ad)
// e.g. <= 0.66 LSB over 10,000 steps (the tests assert 1 LSB).
// Saturation: r - y and y - y_old saturate at the Q16.16 range (+-32768 input
// units); every sum saturates in int64; D is clamped to the Q16.16 range and
// I to [umin, umax]; so every input sequence gives umin <= u <= umax.
//
// Anti-windup: back-calculation with tracking time Tt (br = h / Tt; Tt < h is
// taken as Tt = h), and in any case I is clamped to the output range. Only
// with integral action: for a P/PD controller I is a bias that only manual
// mode and gain changes set.
// Caveat of the clamp: at steady state I = u - K (b - 1) r, which must lie in
// [umin, umax]. With b < 1 and large |r| (e.g. absolute positions) the clamp
// binds and leaves an offset; use b = 1 there.
class Pid {
 public:
  // Validates and applies the configuration; the state is kept, so it can be
  // called while running. If K or b change, I is adjusted so that v at the
  // last (r, y) is unchanged: I += K_old (b_old r - y) - K_new (b_new r - y)
  // (bumpless unless the new I is clamped by the output limits).
  // Returns out_of_range, and changes nothing, when h <= 0, a time < 0 or
  // umin > umax.
  hal::Status configure(const PidConfig& config);
  static bool accepts(const PidConfig& config);  // whether configure() takes it

  // One sample: returns u, in [umin, umax].
  Q16_16 step(Q16_16 setpoint, Q16_16 measurement, Q16_16 feed_forward = Q16_16{});

  // Switching to manual holds the last output as the manual output (so it does
  // not bump either); in manual, I tracks the manual output so that switching
  // back to automatic does not bump.
  void set_mode(PidMode mode);
  void set_manual_output(Q16_16 output) { manual_output_ = output; }

  // Clears I, D and the sample memory; keeps configuration, mode and manual output.
  void reset();

  PidMode mode() const { return mode_; }
  Q16_16 output() const { return output_; }  // last u
  Q16_16 integral() const { return from_wide<16>(integral_q32_); }
  const PidConfig& config() const { return config_; }
  const PidCoefficients& coefficients() const { return coefficients_; }

 private:
  PidConfig config_{};
  PidCoefficients coefficients_{};
  PidMode mode_ = PidMode::automatic;
  Q16_16 manual_output_{};
  Q16_16 output_{};
  bool has_last_sample_ = false;
  Q16_16 last_setpoint_{};
  Q16_16 last_measurement_{};
  int64_t integral_q32_ = 0;
  int64_t derivative_q32_ = 0;
};

// Parallel PID in CMSIS-DSP's velocity form, on error samples x (Fixed<F>):
//   y[n] = y[n-1] + A0 x[n] + A1 x[n-1] + A2 x[n-2]
//   A0 = Kp + Ki + Kd, A1 = -(Kp + 2 Kd), A2 = Kd   (each saturated to Fixed<F>)
// with per-sample gains (Ki = K h / Ti, Kd = K Td / h). This is exactly the
// law of arm_pid_q31 (F = 31) and arm_pid_q15, but with a 64-bit accumulator
// for y that keeps 2F fractional bits: the output is y rounded to nearest
// (ties toward +infinity), |error| <= 0.5 LSB at every step, whereas CMSIS
// truncates each step's increment into y (error up to n LSB after n steps).
// Overflow: the increment and y saturate in int64, and y is clamped to the
// range of Fixed<F>; the output saturates, never wraps (CMSIS q31 wraps).
template <int FracBits>
class VelocityPid {
 public:
  using Value = Fixed<FracBits>;
  struct Gains {
    Value kp{};
    Value ki{};
    Value kd{};
  };

  // Computes A0, A1, A2; keeps the state (like arm_pid_init_*(S, 0)).
  void configure(const Gains& gains) {
    a0_ = gains.kp + gains.ki + gains.kd;
    a1_ = -((gains.kd + gains.kd) + gains.kp);  // CMSIS's saturation order
    a2_ = gains.kd;
  }

  Value step(Value error) {
    // Each product is < 2^62 in magnitude; only the sums can saturate.
    int64_t increment = int64_t{a0_.raw()} * error.raw();
    increment = sat_add64(increment, int64_t{a1_.raw()} * error1_.raw());
    increment = sat_add64(increment, int64_t{a2_.raw()} * error2_.raw());
    output_acc_ = std::clamp(sat_add64(output_acc_, increment), kAccMin, kAccMax);
    error2_ = error1_;
    error1_ = error;
    return output();
  }

  // Clears the state, keeps the coefficients (like arm_pid_reset_*).
  void reset() {
    error1_ = Value{};
    error2_ = Value{};
    output_acc_ = 0;
  }

  Value output() const { return Value::from_raw(static_cast<int32_t>(rshift_round(output_acc_, FracBits))); }
  Value a0() const { return a0_; }
  Value a1() const { return a1_; }
  Value a2() const { return a2_; }

 private:
  // y with 2F fractional bits, limited to the range of Value.
  static constexpr int64_t kAccMin = int64_t{kInt32Min} * (int64_t{1} << FracBits);
  static constexpr int64_t kAccMax = int64_t{kInt32Max} * (int64_t{1} << FracBits);

  Value a0_{};
  Value a1_{};
  Value a2_{};
  Value error1_{};
  Value error2_{};
  int64_t output_acc_ = 0;
};

}  // namespace aa::fw
