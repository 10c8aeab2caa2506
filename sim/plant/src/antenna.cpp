#include "aa/plant/antenna.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace aa::plant {

namespace {

// Table step in u. Cubic Hermite error <= h^4 / 384 max|E''''| and |E''''| <= 1
// for this aperture (radius normalised to 1), so <= 4e-8 at h = 1/16: far below
// the scatter floor (|E| ~ 3e-3 at -49 dB).
constexpr double kTableStepU = 1.0 / 16.0;
// Below this u the series limit is used instead of J_n(u) / u^n (0 / 0 at 0);
// the first term left out, (u^2/4)^3 / (6 (n+1)(n+2)(n+3)), is < 1e-21 here.
constexpr double kSeriesLimitU = 1e-3;

double deg_from_rad(double rad) { return rad * 180.0 / std::numbers::pi; }

// n! 2^n J_n(u) / u^n, normalised to 1 at u = 0; even in u.
double normalized_bessel(int n, double u) {
  const double a = std::fabs(u);
  if (a < kSeriesLimitU) {
    const double x = a * a / 4.0;
    return 1.0 - x / (n + 1) + x * x / (2.0 * (n + 1) * (n + 2));
  }
  double scale = 1.0;  // 2^n n!
  for (int k = 1; k <= n; ++k) scale *= 2.0 * k;
  return scale * std::cyl_bessel_j(static_cast<double>(n), a) / std::pow(a, n);
}

// dE/du of normalized_bessel(n, .): d/du [J_n(u) / u^n] = -J_{n+1}(u) / u^n,
// which is -u / (2 (n+1)) times the next order's normalised function.
double normalized_bessel_slope(int n, double u) {
  return -u / (2.0 * (n + 1)) * normalized_bessel(n + 1, u);
}

// First positive zero of J_n above u_from (found by a scan fine enough not to
// skip a pair of zeros, they are > 3 apart, then bisection).
double first_bessel_zero_above(int n, double u_from) {
  constexpr double kScanStep = 0.25;
  const auto j = [n](double u) { return std::cyl_bessel_j(static_cast<double>(n), u); };
  double lo = u_from;
  double hi = u_from + kScanStep;
  while (std::signbit(j(lo)) == std::signbit(j(hi))) {
    lo = hi;
    hi += kScanStep;
  }
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::signbit(j(lo)) == std::signbit(j(mid)) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

double dish_peak_gain_dbi(double diameter_m, double efficiency, double wavelength_m) {
  const double x = std::numbers::pi * diameter_m / wavelength_m;
  return 10.0 * std::log10(efficiency * x * x);
}

double aperture_field(int taper_p, double u) { return normalized_bessel(taper_p + 1, u); }

double f699_envelope_dbi(double phi_deg, double d_over_lambda, double gmax_dbi) {
  const double phi = std::fabs(phi_deg);
  const double log_dl = std::log10(d_over_lambda);
  const double g1 = 2.0 + 15.0 * log_dl;
  const double phi_m = 20.0 / d_over_lambda * std::sqrt(std::fmax(gmax_dbi - g1, 0.0));
  const bool small = d_over_lambda <= 100.0;
  const double phi_r = small ? 100.0 / d_over_lambda : 15.85 * std::pow(d_over_lambda, -0.6);
  if (phi < phi_m) return gmax_dbi - 2.5e-3 * (d_over_lambda * phi) * (d_over_lambda * phi);
  if (phi < phi_r) return g1;
  if (phi < 48.0) return (small ? 52.0 - 10.0 * log_dl : 32.0) - 25.0 * std::log10(phi);
  return small ? 10.0 - 10.0 * log_dl : -10.0;
}

AntennaPattern::AntennaPattern(const AntennaParams& params, double frequency_hz)
    : params_(params) {
  if (!(params.diameter_m > 0.0) || !(params.efficiency > 0.0 && params.efficiency <= 1.0) ||
      params.taper_p < 0 || params.taper_p > 3 || !std::isfinite(params.scatter_floor_dbi) ||
      !(frequency_hz > 0.0)) {
    throw std::invalid_argument(
        "AntennaPattern: diameter, efficiency, taper_p or frequency out of range");
  }
  wavelength_m_ = kSpeedOfLightMPerS / frequency_hz;
  d_over_lambda_ = params.diameter_m / wavelength_m_;
  u_per_sin_ = std::numbers::pi * d_over_lambda_;
  peak_gain_dbi_ = dish_peak_gain_dbi(params.diameter_m, params.efficiency, wavelength_m_);
  peak_gain_lin_ = std::pow(10.0, peak_gain_dbi_ / 10.0);
  floor_lin_ = std::pow(10.0, params.scatter_floor_dbi / 10.0);

  // Nulls of E are the zeros of J_{p+1}; its extrema (dE/du = 0) the zeros of
  // J_{p+2}, the first one after the first null being the first sidelobe.
  const int n = params.taper_p + 1;
  const double u_null = first_bessel_zero_above(n, 1.0);
  const double u_sidelobe = first_bessel_zero_above(n + 1, u_null);
  u_null_ = u_null;
  double scale = 1.0;  // 2^n n!
  for (int k = 1; k <= n; ++k) scale *= 2.0 * k;
  ring_envelope_lin_ = scale * scale * 2.0 / std::numbers::pi;
  if (!(params.f699_margin_db >= 0.0 && params.f699_margin_db <= 40.0)) {
    throw std::invalid_argument("AntennaPattern: f699_margin_db out of range (0 .. 40 dB)");
  }
  if (u_sidelobe >= u_per_sin_) {
    throw std::invalid_argument("AntennaPattern: dish too small for the wavelength");
  }
  // E is monotonic from 1 to 0 over the main lobe: bisect E^2 = 1/2.
  double lo = 0.0;
  double hi = u_null;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double e = normalized_bessel(n, mid);
    (e * e > 0.5 ? lo : hi) = mid;
  }
  const auto angle_deg = [this](double u) { return deg_from_rad(std::asin(u / u_per_sin_)); };
  hpbw_deg_ = 2.0 * angle_deg(0.5 * (lo + hi));
  first_null_deg_ = angle_deg(u_null);
  first_sidelobe_ = {angle_deg(u_sidelobe),
                     20.0 * std::log10(std::fabs(normalized_bessel(n, u_sidelobe)))};

  // Nodes 0 .. ceil(u_max / h) + 1: interval i and node i + 1 exist for every u <= u_max.
  // Each is computed when first read (node()): a run reads the few near its
  // pointing errors, and all of them (two Bessel functions each, thousands
  // for a large dish) took most of a short run's start-up.
  const auto count = static_cast<std::size_t>(std::ceil(u_per_sin_ / kTableStepU)) + 2;
  field_.assign(count, kNotYet);
  slope_times_step_.resize(count);
}

void AntennaPattern::node(std::size_t i) const {
  if (!std::isnan(field_[i])) return;
  const int n = params_.taper_p + 1;
  const double u = static_cast<double>(i) * kTableStepU;
  field_[i] = normalized_bessel(n, u);
  slope_times_step_[i] = kTableStepU * normalized_bessel_slope(n, u);
}

double AntennaPattern::aperture_field_interp(double u) const {
  const double t = u / kTableStepU;
  const auto i = static_cast<std::size_t>(t);  // <= size - 2 since u <= u_per_sin_
  node(i);
  node(i + 1);
  const double s = t - static_cast<double>(i);
  const double r = 1.0 - s;
  // Cubic Hermite basis on [i, i+1] with the exact slopes at both ends.
  return (1.0 + 2.0 * s) * r * r * field_[i] + s * r * r * slope_times_step_[i] +
         s * s * (3.0 - 2.0 * s) * field_[i + 1] - s * s * r * slope_times_step_[i + 1];
}

double AntennaPattern::gain_dbi(double off_axis_rad) const {
  const double theta = std::fabs(off_axis_rad);
  // sin(theta) folds back past 90 deg; behind the dish only scatter is left.
  if (theta > std::numbers::pi / 2.0) return params_.scatter_floor_dbi;
  const double u = u_per_sin_ * std::sin(theta);
  const double e = aperture_field_interp(u);
  return 10.0 * std::log10(peak_gain_lin_ * far_sidelobe_power(u, theta, e * e) + floor_lin_);
}

double AntennaPattern::far_sidelobe_power(double u, double theta_rad, double e2) const {
  if (params_.far_sidelobes == AntennaParams::FarSidelobes::aperture || u <= u_null_) return e2;
  // The ring: E^2 over its asymptotic envelope (1 on a sidelobe's crest, 0 in
  // a null); the level: F.699 less the margin, capped at the first sidelobe.
  const double ring = std::min(1.0, e2 * std::pow(u, 2 * params_.taper_p + 3) / ring_envelope_lin_);
  const double envelope_dbi =
      std::min(f699_envelope_dbi(deg_from_rad(theta_rad), d_over_lambda_, peak_gain_dbi_) - params_.f699_margin_db,
               peak_gain_dbi_ + first_sidelobe_.level_db);
  return std::max(e2, std::pow(10.0, (envelope_dbi - peak_gain_dbi_) / 10.0) * ring);
}

}  // namespace aa::plant
