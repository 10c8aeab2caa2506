#pragma once
// Geared DC motor axes (Nise, armature-controlled DC motor, armature
// inductance neglected). At the motor shaft:
//   theta_m / E_a = (Kt/(Ra*Jm)) / ( s * (s + (Dm + Kt*Kb/Ra)/Jm) )
//   Jm = Ja + JL*(N1/N2)^2,  Dm = Da + DL*(N1/N2)^2,  theta_load = theta_m*(N1/N2)
// The load inertia and damping are referred to the motor shaft through the gear.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

namespace aa::plant {

// Default driver supply: the terminal voltage saturates at +/- this value.
inline constexpr double kDefaultSupplyV = 7.2;

// Physical parameters of one axis. Several identical motors may be wired in
// parallel on the one driver output; each then carries its own share (jl, dl)
// of the load, so the axis moves like one motor with that share.
struct MotorParams {
  /** Armature (rotor) inertia Ja, kg m^2. */
  double ja_kgm2 = 0.0;
  /** Armature viscous damping Da, N m s/rad. */
  double da_nms_per_rad = 0.0;
  /** Load inertia JL carried by one motor, at the load shaft, kg m^2. */
  double jl_kgm2 = 0.0;
  /** Load viscous damping DL carried by one motor, at the load shaft, N m s/rad. */
  double dl_nms_per_rad = 0.0;
  /** Teeth of the gear on the motor shaft (N1, N5), count. */
  int gear_motor_teeth = 1;
  /** Teeth of the gear on the load shaft (N2, N6), count. */
  int gear_load_teeth = 1;
  /** Torque constant over armature resistance Kt/Ra, N m/V. */
  double kt_over_ra_nm_per_v = 0.0;
  /** Back-emf constant Kb, V s/rad (numerically equal to Kt in N m/A in SI). */
  double kb_vs_per_rad = 0.0;
  /** Identical motors electrically in parallel on the driver output, count. */
  int motors_in_parallel = 1;
  /** Spring-applied (power-off) holding brake on each motor shaft: Coulomb
      torque while engaged, N m at the motor shaft (0: no brake). */
  double brake_torque_nm = 3.0;
  /** Engaging takes this long after the brake coil loses power, s. */
  double brake_engage_s = 0.010;
};

// Horizontal axis: M1 and M2 in parallel on the conveyor, gear 50:200.
// The paper prints Jm = 0.1374 and Dm = 0.05375 and derives its transfer
// function 0.1455/(s(s+0.4678)) from them, although its own JL = 0.5 would give
// Jm = 0.13125. We follow the printed Jm: JL = (0.1374 - 0.1) * (200/50)^2
// = 0.5984 kg m^2, and DL = 0.7 N m s/rad (Dm = 0.05375).
MotorParams horizontal_defaults();

// Vertical axis: M3 alone, gear 100:70 (the load turns 100/70 times the
// motor). JL and DL are chosen to give the paper's Jm = 1.11 and Dm = 1.43:
// JL = (1.11 - 0.1)/(100/70)^2, DL = (1.43 - 0.01)/(100/70)^2.
// Transfer function 0.0180/(s(s+1.2978)).
MotorParams vertical_defaults();

// Constants derived from MotorParams, all referred to the motor shaft.
struct MotorConstants {
  /** Total inertia Jm, kg m^2. */
  double jm_kgm2;
  /** Total viscous damping Dm, N m s/rad. */
  double dm_nms_per_rad;
  /** Armature resistance Ra = Kb/(Kt/Ra), ohm (Kt = Kb in SI). */
  double ra_ohm;
  /** Load angle per motor angle N_motor/N_load, rad/rad. */
  double gear_ratio;
  /** Transfer-function gain K = Kt/(Ra Jm), rad/(V s^2). */
  double tf_gain_k;
  /** Transfer-function pole a = (Dm + Kt Kb/Ra)/Jm with the terminals driven, 1/s. */
  double tf_pole_a_per_s;
  /** Pole with the terminals open (no current, damping Dm only): Dm/Jm, 1/s. */
  double coast_pole_per_s;

  // Final motor speed under a constant terminal voltage: K*V/a.
  double steady_motor_rate_rad_s(double volts) const;
  double steady_load_rate_rad_s(double volts) const;
};

// Throws std::invalid_argument if a parameter is out of its physical range.
MotorConstants motor_constants(const MotorParams& params);

// How the motor terminals are connected during a step.
enum class Terminal : uint8_t {
  driven,  // held at a voltage by the H-bridge (0 V when braking: terminals shorted)
  open,    // coasting or disconnected by the relay: no current, only Dm acts
};

// End of travel at the load, symmetric about q = 0.
struct TravelLimits {
  /** Limit switch pressed while |q| >= this, deg. */
  double limit_switch_deg = 45.0;
  /** Mechanical stop: the load cannot pass |q| = this, deg. */
  double hard_stop_deg = 47.0;
};

// One axis: the motor(s), gear and load, with end stops. State (theta_m, omega_m)
// at the motor shaft, advanced with the exact zero-order-hold discretization.
class GearedMotorAxis {
 public:
  // Throws std::invalid_argument on bad parameters, a non-positive supply, or
  // limits with 0 <= limit_switch_deg <= hard_stop_deg violated.
  explicit GearedMotorAxis(const MotorParams& params, double supply_v = kDefaultSupplyV,
                           const TravelLimits& limits = {});

  // Advances by dt_s (> 0) with the terminals as given; volts (driven only) is
  // clamped to +/- supply and held over the step. Defined inline below: the
  // world steps both axes every 1 ms.
  void step(double dt_s, Terminal terminal, double volts);

  // Holding brake (MotorParams::brake_*): engaged acts brake_engage_s later
  // and then stops the shaft (and holds it against the motor); released acts at once.
  void set_brake(bool engaged);
  bool brake_acting() const { return brake_engaged_ && brake_engaged_for_s_ >= params_.brake_engage_s; }
  // Fault injection: a jammed gear holds the load where it is (the motor stalls).
  void set_jammed(bool jammed) { jammed_ = jammed; }

  // Places the axis at rest at load angle q (clamped to the hard stops; resting
  // on a stop is not counted as a contact).
  void set_load_angle_rad(double q_rad);

  double motor_angle_rad() const { return x_(0); }
  double motor_rate_rad_s() const { return x_(1); }
  double load_angle_rad() const { return x_(0) * constants_.gear_ratio; }
  double load_rate_rad_s() const { return x_(1) * constants_.gear_ratio; }

  // Armature current of one motor at the end of the last step, with the last
  // step's terminal voltage: (V - Kb*omega_m)/Ra when driven, 0 when open.
  double motor_current_a() const;
  // Current out of the driver into all parallel motors.
  double supply_current_a() const { return motor_current_a() * params_.motors_in_parallel; }
  // Terminal voltage applied during the last step (0 when open).
  double terminal_volts() const { return last_volts_; }

  bool at_hard_stop() const { return stop_ != Stop::none; }
  bool limit_low_pressed() const { return x_(0) <= -limit_switch_motor_rad_; }
  bool limit_high_pressed() const { return x_(0) >= limit_switch_motor_rad_; }
  // New contacts with either hard stop since construction.
  int hard_stop_contacts() const { return hard_stop_contacts_; }

  const MotorParams& params() const { return params_; }
  const MotorConstants& constants() const { return constants_; }
  double supply_v() const { return supply_v_; }

 private:
  enum class Stop : uint8_t { none, low, high };

  // x(k+1) = phi * x(k) + gamma * volts, for one (dt, terminal) pair.
  struct Discretization {
    double dt_s = 0.0;  // 0: not computed yet
    Eigen::Matrix2d phi = Eigen::Matrix2d::Identity();
    Eigen::Vector2d gamma = Eigen::Vector2d::Zero();
  };

  const Discretization& discretization(double dt_s, Terminal terminal);
  void apply_hard_stops();
  [[noreturn]] static void bad_step();  // throws std::invalid_argument

  MotorParams params_;
  MotorConstants constants_;
  double supply_v_;
  double limit_switch_motor_rad_;  // limits converted to motor angle once, so
  double hard_stop_motor_rad_;     // comparisons and clamps agree exactly
  Eigen::Vector2d x_ = Eigen::Vector2d::Zero();  // theta_m rad, omega_m rad/s
  Terminal last_terminal_ = Terminal::open;
  double last_volts_ = 0.0;
  Stop stop_ = Stop::none;
  int hard_stop_contacts_ = 0;
  bool brake_engaged_ = false;
  double brake_engaged_for_s_ = 0.0;
  bool jammed_ = false;
  // One cache entry per terminal mode; the step size rarely changes.
  std::array<Discretization, 2> cache_;
};

[[gnu::always_inline]] inline void GearedMotorAxis::step(double dt_s, Terminal terminal, double volts) {
  if (!(dt_s > 0.0)) [[unlikely]] bad_step();
  const double v = terminal == Terminal::driven ? std::clamp(volts, -supply_v_, supply_v_) : 0.0;
  const Discretization& cached = cache_[terminal == Terminal::driven ? 0 : 1];
  const Discretization& d = cached.dt_s == dt_s ? cached : discretization(dt_s, terminal);
  const Eigen::Vector2d before = x_;
  // x = phi x + gamma v, written out: each row's product, then its input
  // term, the sums Eigen's (phi * x) + (gamma * v) forms, in that order
  // (the same doubles; the expression built a temporary every step).
  const double x0 = x_(0);
  const double x1 = x_(1);
  const double p0 = d.phi(0, 0) * x0 + d.phi(0, 1) * x1;
  const double p1 = d.phi(1, 0) * x0 + d.phi(1, 1) * x1;
  x_(0) = p0 + d.gamma(0) * v;
  x_(1) = p1 + d.gamma(1) * v;
  if (brake_engaged_) brake_engaged_for_s_ += dt_s;
  if (jammed_) {
    x_ << before(0), 0.0;
  } else if (brake_acting()) {
    // Coulomb friction: slows the shaft by at most T/Jm dt and holds it at
    // rest; the angle follows the mean rate over the step.
    const double dw = params_.brake_torque_nm / constants_.jm_kgm2 * dt_s;
    const double w = x_(1);
    x_(1) = std::abs(w) <= dw ? 0.0 : w - std::copysign(dw, w);
    x_(0) = before(0) + 0.5 * (before(1) + x_(1)) * dt_s;
  }
  last_terminal_ = terminal;
  last_volts_ = v;
  apply_hard_stops();
}

[[gnu::always_inline]] inline void GearedMotorAxis::apply_hard_stops() {
  Stop now = Stop::none;
  if (x_(0) >= hard_stop_motor_rad_) {
    x_(0) = hard_stop_motor_rad_;
    x_(1) = std::min(x_(1), 0.0);  // the stop absorbs outward motion only
    now = Stop::high;
  } else if (x_(0) <= -hard_stop_motor_rad_) {
    x_(0) = -hard_stop_motor_rad_;
    x_(1) = std::max(x_(1), 0.0);
    now = Stop::low;
  }
  if (now != Stop::none && now != stop_) ++hard_stop_contacts_;
  stop_ = now;
}

}  // namespace aa::plant
