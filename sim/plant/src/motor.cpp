#include "aa/plant/motor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace aa::plant {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

// Common parts of both axes (the paper's values for all three motors).
constexpr double kJaKgm2 = 0.1;
constexpr double kDaNmsPerRad = 0.01;
constexpr double kKtOverRaNmPerV = 0.02;
constexpr double kKbVsPerRad = 0.5290;

// (1 - e^-x)/x, exact near 0 through expm1.
double phi1(double x) { return x == 0.0 ? 1.0 : -std::expm1(-x) / x; }

// (x - 1 + e^-x)/x^2. The direct form cancels badly for small x (the usual
// case: x = pole*dt ~ 1e-3 at 1 kHz), so use its series there:
// sum_n (-x)^n/(n+2)! = (1/2)(1 - x/3 (1 - x/4 (1 - ...))), in Horner form up
// to x^10/12! (the next term is below 1e-18 for |x| < 0.1).
double phi2(double x) {
  if (std::abs(x) < 0.1) {
    double nested = 1.0;
    for (int k = 12; k >= 3; --k) nested = 1.0 - x / k * nested;
    return 0.5 * nested;
  }
  return (x + std::expm1(-x)) / (x * x);
}

void require(bool ok, const char* message) {
  if (!ok) throw std::invalid_argument(message);
}

}  // namespace

MotorParams horizontal_defaults() {
  MotorParams p;
  p.ja_kgm2 = kJaKgm2;
  p.da_nms_per_rad = kDaNmsPerRad;
  p.jl_kgm2 = (0.1374 - kJaKgm2) * 16.0;  // = 0.5984, gives the printed Jm = 0.1374
  p.dl_nms_per_rad = 0.7;
  p.gear_motor_teeth = 50;
  p.gear_load_teeth = 200;
  p.kt_over_ra_nm_per_v = kKtOverRaNmPerV;
  p.kb_vs_per_rad = kKbVsPerRad;
  p.motors_in_parallel = 2;
  return p;
}

MotorParams vertical_defaults() {
  constexpr double kRatioSquared = (100.0 / 70.0) * (100.0 / 70.0);
  MotorParams p;
  p.ja_kgm2 = kJaKgm2;
  p.da_nms_per_rad = kDaNmsPerRad;
  p.jl_kgm2 = (1.11 - kJaKgm2) / kRatioSquared;
  p.dl_nms_per_rad = (1.43 - kDaNmsPerRad) / kRatioSquared;
  p.gear_motor_teeth = 100;
  p.gear_load_teeth = 70;
  p.kt_over_ra_nm_per_v = kKtOverRaNmPerV;
  p.kb_vs_per_rad = kKbVsPerRad;
  p.motors_in_parallel = 1;
  return p;
}

double MotorConstants::steady_motor_rate_rad_s(double volts) const {
  return tf_gain_k * volts / tf_pole_a_per_s;
}

double MotorConstants::steady_load_rate_rad_s(double volts) const {
  return steady_motor_rate_rad_s(volts) * gear_ratio;
}

MotorConstants motor_constants(const MotorParams& p) {
  require(p.ja_kgm2 > 0.0, "MotorParams: ja_kgm2 must be > 0");
  require(p.da_nms_per_rad >= 0.0, "MotorParams: da_nms_per_rad must be >= 0");
  require(p.jl_kgm2 >= 0.0, "MotorParams: jl_kgm2 must be >= 0");
  require(p.dl_nms_per_rad >= 0.0, "MotorParams: dl_nms_per_rad must be >= 0");
  require(p.gear_motor_teeth > 0 && p.gear_load_teeth > 0, "MotorParams: gear teeth must be > 0");
  require(p.kt_over_ra_nm_per_v > 0.0, "MotorParams: kt_over_ra_nm_per_v must be > 0");
  require(p.kb_vs_per_rad > 0.0, "MotorParams: kb_vs_per_rad must be > 0");
  require(p.motors_in_parallel >= 1, "MotorParams: motors_in_parallel must be >= 1");
  require(p.brake_torque_nm >= 0.0 && p.brake_engage_s >= 0.0, "MotorParams: brake torque and engage time must be >= 0");

  MotorConstants c{};
  c.gear_ratio = static_cast<double>(p.gear_motor_teeth) / p.gear_load_teeth;
  const double n2 = c.gear_ratio * c.gear_ratio;
  c.jm_kgm2 = p.ja_kgm2 + p.jl_kgm2 * n2;
  c.dm_nms_per_rad = p.da_nms_per_rad + p.dl_nms_per_rad * n2;
  // In SI, Kt [N m/A] = Kb [V s/rad], so Ra follows from Kt/Ra and Kb.
  c.ra_ohm = p.kb_vs_per_rad / p.kt_over_ra_nm_per_v;
  c.tf_gain_k = p.kt_over_ra_nm_per_v / c.jm_kgm2;
  c.tf_pole_a_per_s = (c.dm_nms_per_rad + p.kt_over_ra_nm_per_v * p.kb_vs_per_rad) / c.jm_kgm2;
  c.coast_pole_per_s = c.dm_nms_per_rad / c.jm_kgm2;
  return c;
}

GearedMotorAxis::GearedMotorAxis(const MotorParams& params, double supply_v, const TravelLimits& limits)
    : params_(params), constants_(motor_constants(params)), supply_v_(supply_v) {
  require(supply_v > 0.0, "GearedMotorAxis: supply_v must be > 0");
  require(limits.limit_switch_deg >= 0.0 && limits.limit_switch_deg <= limits.hard_stop_deg,
          "GearedMotorAxis: need 0 <= limit_switch_deg <= hard_stop_deg");
  limit_switch_motor_rad_ = limits.limit_switch_deg * kDegToRad / constants_.gear_ratio;
  hard_stop_motor_rad_ = limits.hard_stop_deg * kDegToRad / constants_.gear_ratio;
}

const GearedMotorAxis::Discretization& GearedMotorAxis::discretization(double dt_s, Terminal terminal) {
  Discretization& d = cache_[terminal == Terminal::driven ? 0 : 1];
  if (d.dt_s == dt_s) return d;
  // theta' = omega, omega' = -pole*omega + gain*V. Exact over dt with V held:
  //   phi   = [[1, dt*phi1(x)], [0, e^-x]],  x = pole*dt
  //   gamma = gain * [dt^2*phi2(x), dt*phi1(x)]
  // Open terminals carry no current, so no input acts (gain 0).
  const double pole = terminal == Terminal::driven ? constants_.tf_pole_a_per_s : constants_.coast_pole_per_s;
  const double gain = terminal == Terminal::driven ? constants_.tf_gain_k : 0.0;
  const double x = pole * dt_s;
  d.dt_s = dt_s;
  d.phi << 1.0, dt_s * phi1(x), 0.0, std::exp(-x);
  d.gamma << gain * dt_s * dt_s * phi2(x), gain * dt_s * phi1(x);
  return d;
}

void GearedMotorAxis::bad_step() { throw std::invalid_argument("GearedMotorAxis::step: dt_s must be > 0"); }

void GearedMotorAxis::set_brake(bool engaged) {
  if (engaged && !brake_engaged_) brake_engaged_for_s_ = 0.0;
  brake_engaged_ = engaged;
}

void GearedMotorAxis::set_load_angle_rad(double q_rad) {
  x_(0) = std::clamp(q_rad / constants_.gear_ratio, -hard_stop_motor_rad_, hard_stop_motor_rad_);
  x_(1) = 0.0;
  stop_ = x_(0) >= hard_stop_motor_rad_    ? Stop::high
          : x_(0) <= -hard_stop_motor_rad_ ? Stop::low
                                           : Stop::none;
}

double GearedMotorAxis::motor_current_a() const {
  if (last_terminal_ == Terminal::open) return 0.0;
  return (last_volts_ - params_.kb_vs_per_rad * x_(1)) / constants_.ra_ohm;
}

}  // namespace aa::plant
