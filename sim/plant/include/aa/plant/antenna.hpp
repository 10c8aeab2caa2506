#pragma once
// Radiation pattern of a parabolic dish: a circular aperture with a
// (1 - r^2)^p illumination taper, giving a main lobe with real nulls and
// sidelobes, plus a scatter floor that fills the nulls and is all that is left
// behind the dish. Also the ITU-R F.699 reference envelope used to check it.
#include <cstddef>
#include <limits>
#include <vector>

namespace aa::plant {

inline constexpr double kSpeedOfLightMPerS = 299'792'458.0;  // [m/s]

struct AntennaParams {
  double diameter_m = 0.3;  // [m] aperture diameter D
  // [1] aperture efficiency eta, 0 < eta <= 1. Sets the peak gain only; the
  // shape of the pattern comes from taper_p.
  double efficiency = 0.6;
  // [1] illumination exponent p of (1 - r^2)^p, 0 (uniform) .. 3. More taper:
  // wider main lobe, lower sidelobes (p = 1: -24.6 dB, p = 2: -30.6 dB).
  int taper_p = 1;
  // [dBi] scatter floor (feed spillover, strut and surface scatter), added in
  // power to the aperture pattern: nulls are never deeper than this, and it is
  // the whole gain beyond 90 deg off axis.
  double scatter_floor_dbi = -10.0;
  // Far sidelobes beyond the first null: the aperture's own (they fall as
  // u^-(2p+3), under the scatter floor a few degrees out), or the aperture's
  // rings under the ITU-R F.699 envelope less f699_margin_db (a real dish's
  // far sidelobes follow its 25 log10(phi) shape a few dB below it), never
  // above the aperture's first sidelobe.
  enum class FarSidelobes { aperture, f699 };
  FarSidelobes far_sidelobes = FarSidelobes::aperture;
  double f699_margin_db = 3.0;  // [dB] with f699: how far below the envelope
};

// [dBi] 10 log10(eta (pi D / lambda)^2): peak gain of a dish.
double dish_peak_gain_dbi(double diameter_m, double efficiency, double wavelength_m);

// [1] Far field of the (1 - r^2)^p tapered circular aperture, normalised to
// E(0) = 1 and signed (it changes sign at each null):
//   E(u) = 2^(p+1) (p+1)! J_{p+1}(u) / u^(p+1),  u = pi (D / lambda) sin(theta).
// Evaluates the Bessel function (slow, ~0.15-0.6 us); the exact reference.
double aperture_field(int taper_p, double u);

// [dBi] ITU-R F.699-7 reference envelope of fixed-service dish antennas (the
// level sidelobes should stay under), for 1..70 GHz. phi_deg: off-axis angle
// [deg], 0..180 (sign ignored); d_over_lambda: D / lambda [1]; gmax_dbi: peak
// gain. Both branches (D/lambda <= 100 and > 100) are implemented. When gmax
// is below the first-sidelobe level G1 (tiny dishes) the main-lobe part is
// empty: the envelope starts at G1.
double f699_envelope_dbi(double phi_deg, double d_over_lambda, double gmax_dbi);

struct Sidelobe {
  double angle_deg;  // [deg] off-axis angle of the sidelobe's peak
  double level_db;   // [dB] its level relative to the main-lobe peak (< 0)
};

// Gain of our dish versus off-axis angle. The pattern is rotationally
// symmetric (the off-axis angle is all that matters). Cheap to call; its
// table fills as it is read, so one instance serves one thread at a time.
class AntennaPattern {
 public:
  // Throws std::invalid_argument on non-physical params or a dish too small
  // for the wavelength (first sidelobe not in the forward half-space).
  AntennaPattern(const AntennaParams& params, double frequency_hz);

  // [dBi] Gain at off_axis_rad [rad] from boresight, any sign (|angle| used;
  // meaningful range 0..pi). Aperture pattern (from a precomputed table with
  // cubic Hermite interpolation, within 1e-6 of aperture_field) combined in
  // power with the scatter floor; beyond pi/2 (behind the dish) the floor only.
  double gain_dbi(double off_axis_rad) const;

  // Features of the aperture pattern (without the floor), found numerically at
  // construction: the full width between the -3.01 dB points, the first zero,
  // and the first sidelobe's peak.
  double hpbw_deg() const { return hpbw_deg_; }                // [deg]
  double first_null_deg() const { return first_null_deg_; }    // [deg]
  Sidelobe first_sidelobe() const { return first_sidelobe_; }
  double peak_gain_dbi() const { return peak_gain_dbi_; }      // [dBi] aperture gain on axis
  double wavelength_m() const { return wavelength_m_; }        // [m]
  double d_over_lambda() const { return d_over_lambda_; }      // [1]
  const AntennaParams& params() const { return params_; }

 private:
  double aperture_field_interp(double u) const;

  AntennaParams params_;
  double wavelength_m_;
  double d_over_lambda_;
  double u_per_sin_;  // pi D / lambda: u at 90 deg
  double peak_gain_dbi_;
  double peak_gain_lin_;
  double floor_lin_;
  double u_null_;             // the first null, in u
  double ring_envelope_lin_;  // E^2's asymptotic envelope is this / u^(2p+3): (2^n n!)^2 2 / pi, n = p + 1
  // [1] E^2 at u, theta: the aperture's, or with far_sidelobes f699 its rings under the envelope.
  double far_sidelobe_power(double u, double theta_rad, double e2) const;
  double hpbw_deg_;
  double first_null_deg_;
  Sidelobe first_sidelobe_;
  // Computes node i of the table unless it has been (the same values as
  // computing every node at construction, in any order of calls).
  void node(std::size_t i) const;
  static constexpr double kNotYet = std::numeric_limits<double>::quiet_NaN();  // a node not computed yet

  // E(u) and h dE/du at u = i h, h = kTableStepU, for u in 0 .. u_per_sin_;
  // filled on first use (so one instance is not for concurrent threads).
  mutable std::vector<double> field_;
  mutable std::vector<double> slope_times_step_;
};

}  // namespace aa::plant
