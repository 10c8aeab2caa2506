#include "aa/plant/antenna.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace aa::plant {
namespace {

constexpr double kFrequencyHz = 38.5e9;

double rad(double deg) { return deg * std::numbers::pi / 180.0; }

AntennaParams dish(double diameter_m, int taper_p) {
  AntennaParams p;
  p.diameter_m = diameter_m;
  p.taper_p = taper_p;
  return p;
}

TEST(AntennaPattern, PeakGainOfTheDefaultDish) {
  const AntennaPattern a(AntennaParams{}, kFrequencyHz);
  EXPECT_NEAR(a.wavelength_m(), 7.787e-3, 0.001e-3);
  EXPECT_NEAR(a.peak_gain_dbi(), 39.42, 0.05);
  // The floor is 49 dB down: on axis it adds almost nothing.
  EXPECT_NEAR(a.gain_dbi(0.0), a.peak_gain_dbi(), 1e-3);
}

TEST(AntennaPattern, BeamOfTheDefaultTaper) {
  const AntennaPattern a(AntennaParams{}, kFrequencyHz);
  EXPECT_NEAR(a.hpbw_deg(), 1.885, 0.02 * 1.885);
  EXPECT_NEAR(a.first_null_deg(), 2.43, 0.02 * 2.43);
  EXPECT_NEAR(a.first_sidelobe().angle_deg, 3.02, 0.02 * 3.02);
  EXPECT_NEAR(a.first_sidelobe().level_db, -24.6, 0.5);
}

TEST(AntennaPattern, BeamOfTaperTwo) {
  const AntennaPattern a(dish(0.3, 2), kFrequencyHz);
  EXPECT_NEAR(a.hpbw_deg(), 2.19, 0.02 * 2.19);
  EXPECT_NEAR(a.first_sidelobe().angle_deg, 3.59, 0.02 * 3.59);
  EXPECT_NEAR(a.first_sidelobe().level_db, -30.6, 0.5);
}

TEST(AntennaPattern, GainFunctionAgreesWithTheReportedFeatures) {
  for (int p = 0; p <= 3; ++p) {
    SCOPED_TRACE(p);
    const AntennaPattern a(dish(0.3, p), kFrequencyHz);
    const double g0 = a.peak_gain_dbi();
    EXPECT_NEAR(a.gain_dbi(rad(a.hpbw_deg() / 2.0)), g0 - 3.0103, 0.005);
    // The null is filled by the scatter floor, not deeper.
    EXPECT_NEAR(a.gain_dbi(rad(a.first_null_deg())), a.params().scatter_floor_dbi, 0.05);
    // The sidelobe level is the aperture pattern's; gain_dbi adds the floor.
    const Sidelobe s = a.first_sidelobe();
    const double floor_lin = std::pow(10.0, a.params().scatter_floor_dbi / 10.0);
    const double with_floor_dbi =
        10.0 * std::log10(std::pow(10.0, (g0 + s.level_db) / 10.0) + floor_lin);
    EXPECT_NEAR(a.gain_dbi(rad(s.angle_deg)), with_floor_dbi, 1e-4);
    // It is a local maximum.
    EXPECT_LT(a.gain_dbi(rad(s.angle_deg - 0.05)), a.gain_dbi(rad(s.angle_deg)));
    EXPECT_LT(a.gain_dbi(rad(s.angle_deg + 0.05)), a.gain_dbi(rad(s.angle_deg)));
  }
}

TEST(AntennaPattern, TwiceTheDiameterHasSixDbMoreAndHalfTheBeam) {
  const AntennaPattern small(AntennaParams{}, kFrequencyHz);
  const AntennaPattern big(dish(0.6, 1), kFrequencyHz);
  EXPECT_NEAR(big.peak_gain_dbi(), 45.5, 0.1);
  EXPECT_NEAR(big.hpbw_deg() / small.hpbw_deg(), 0.5, 0.01);
}

TEST(AntennaPattern, MainLobeIsTwelveDbPerHpbwSquared) {
  const AntennaPattern a(AntennaParams{}, kFrequencyHz);
  const double hpbw = a.hpbw_deg();
  for (double x = 0.0; x <= 0.3; x += 0.005) {
    const double loss_db = a.peak_gain_dbi() - a.gain_dbi(rad(x * hpbw));
    EXPECT_NEAR(loss_db, 12.0 * x * x, 0.1) << "theta/HPBW " << x;
  }
}

TEST(AntennaPattern, TableMatchesTheBesselPattern) {
  for (int p = 0; p <= 3; ++p) {
    SCOPED_TRACE(p);
    const AntennaPattern a(dish(0.3, p), kFrequencyHz);
    const double gmax_lin = std::pow(10.0, a.peak_gain_dbi() / 10.0);
    const double floor_lin = std::pow(10.0, a.params().scatter_floor_dbi / 10.0);
    double worst_field = 0.0;
    for (double deg = 0.0; deg <= 90.0; deg += 0.0037) {
      const double u = std::numbers::pi * a.d_over_lambda() * std::sin(rad(deg));
      const double e = aperture_field(p, u);
      const double want_dbi = 10.0 * std::log10(gmax_lin * e * e + floor_lin);
      ASSERT_NEAR(a.gain_dbi(rad(deg)), want_dbi, 1e-4) << deg << " deg";
      // Field error, recovered from the gain above the floor.
      const double got_e2 = (std::pow(10.0, a.gain_dbi(rad(deg)) / 10.0) - floor_lin) / gmax_lin;
      const double got_e = std::sqrt(std::fmax(got_e2, 0.0));
      worst_field = std::fmax(worst_field, std::fabs(got_e - std::fabs(e)));
    }
    EXPECT_LT(worst_field, 1e-6);
  }
}

TEST(AntennaPattern, SeriesLimitJoinsTheBesselFormula) {
  // Either side of the switch-over (u = 1e-3), both agree with the Taylor
  // expansion 1 - u^2 / (4 (p + 2)) (next term ~1e-14 here).
  for (int p = 0; p <= 3; ++p) {
    EXPECT_DOUBLE_EQ(aperture_field(p, 0.0), 1.0);
    for (double u : {0.9e-3, 1.1e-3}) {
      EXPECT_NEAR(aperture_field(p, u), 1.0 - u * u / (4.0 * (p + 2)), 1e-13) << p << " " << u;
    }
    EXPECT_DOUBLE_EQ(aperture_field(p, -2.0), aperture_field(p, 2.0));
  }
}

TEST(AntennaPattern, SymmetricAndFloorOnlyBehindTheDish) {
  const AntennaPattern a(AntennaParams{}, kFrequencyHz);
  EXPECT_DOUBLE_EQ(a.gain_dbi(-rad(3.0)), a.gain_dbi(rad(3.0)));
  // Without the cut-off, sin() would bring the main lobe back at 180 deg.
  EXPECT_DOUBLE_EQ(a.gain_dbi(std::numbers::pi), -10.0);
  EXPECT_DOUBLE_EQ(a.gain_dbi(rad(120.0)), -10.0);
  EXPECT_NEAR(a.gain_dbi(rad(89.999)), a.gain_dbi(rad(90.001)), 0.01);
}

TEST(F699Envelope, ReferenceValuesOfTheDefaultDish) {
  const AntennaPattern a(AntennaParams{}, kFrequencyHz);
  const double dl = a.d_over_lambda();
  const double g = 39.42;  // the reference values were worked out with this Gmax
  EXPECT_NEAR(f699_envelope_dbi(0.5, dl, g), 38.49, 0.02);
  EXPECT_NEAR(f699_envelope_dbi(1.0, dl, g), 35.70, 0.02);
  EXPECT_NEAR(f699_envelope_dbi(2.0, dl, g), 25.79, 0.02);
  EXPECT_NEAR(f699_envelope_dbi(5.0, dl, g), 18.67, 0.02);
  EXPECT_NEAR(f699_envelope_dbi(10.0, dl, g), 11.14, 0.02);
  EXPECT_NEAR(f699_envelope_dbi(48.0, dl, g), -5.86, 0.02);
  EXPECT_NEAR(f699_envelope_dbi(180.0, dl, g), -5.86, 0.02);
  EXPECT_DOUBLE_EQ(f699_envelope_dbi(-5.0, dl, g), f699_envelope_dbi(5.0, dl, g));
}

TEST(F699Envelope, LargeDishBranch) {
  // D/lambda = 200, Gmax 53.7 dBi: G1 = 36.5, phi_r = 15.85 * 200^-0.6 = 0.66 deg.
  const double dl = 200.0;
  const double g = 53.7;
  EXPECT_NEAR(f699_envelope_dbi(0.1, dl, g), g - 2.5e-3 * 400.0, 1e-9);
  EXPECT_NEAR(f699_envelope_dbi(0.5, dl, g), 2.0 + 15.0 * std::log10(dl), 1e-9);
  EXPECT_NEAR(f699_envelope_dbi(10.0, dl, g), 32.0 - 25.0, 1e-9);
  EXPECT_DOUBLE_EQ(f699_envelope_dbi(90.0, dl, g), -10.0);
}

// Everything outside the main lobe, sampled every 0.01 deg out to the back.
void expect_under_envelope(const AntennaPattern& a) {
  const double gmax = a.peak_gain_dbi();
  const auto steps = static_cast<int>(std::ceil((180.0 - a.first_null_deg()) / 0.01));
  for (int i = 0; i <= steps; ++i) {
    const double deg = std::fmin(a.first_null_deg() + 0.01 * i, 180.0);
    ASSERT_LE(a.gain_dbi(rad(deg)), f699_envelope_dbi(deg, a.d_over_lambda(), gmax))
        << deg << " deg";
  }
}

TEST(AntennaPattern, SidelobesStayUnderTheF699Envelope) {
  for (double diameter_m : {0.3, 0.6}) {
    for (int p = 0; p <= 3; ++p) {
      SCOPED_TRACE(::testing::Message() << diameter_m << " m, p = " << p);
      expect_under_envelope(AntennaPattern(dish(diameter_m, p), kFrequencyHz));
    }
  }
}

TEST(AntennaPattern, F699FarSidelobesFollowTheEnvelopeAtTheMargin) {
  // The default dish's own sidelobes sink under the -10 dBi scatter floor
  // by 10 deg; with far_sidelobes = f699 their crests follow the envelope
  // less the margin out to 48 deg, and never exceed it or the first sidelobe.
  AntennaParams p;
  p.far_sidelobes = AntennaParams::FarSidelobes::f699;
  p.f699_margin_db = 3.0;
  const AntennaPattern shaped(p, kFrequencyHz);
  const AntennaPattern own(AntennaParams{}, kFrequencyHz);
  const double gmax = shaped.peak_gain_dbi();
  EXPECT_DOUBLE_EQ(shaped.gain_dbi(rad(1.0)), own.gain_dbi(rad(1.0)));  // the main lobe is the aperture's
  for (double from_deg : {10.0, 20.0, 40.0}) {
    double crest_dbi = -100.0;  // the highest level within a degree: a ring's crest
    for (double deg = from_deg; deg < from_deg + 1.0; deg += 0.005) crest_dbi = std::max(crest_dbi, shaped.gain_dbi(rad(deg)));
    const double envelope_dbi = f699_envelope_dbi(from_deg, shaped.d_over_lambda(), gmax) - 3.0;
    const double with_floor_dbi = 10.0 * std::log10(std::pow(10.0, envelope_dbi / 10.0) + std::pow(10.0, p.scatter_floor_dbi / 10.0));
    EXPECT_NEAR(crest_dbi, with_floor_dbi, 1.0) << from_deg << " deg";
    EXPECT_LT(own.gain_dbi(rad(from_deg)), -9.0) << "the aperture's own: the floor";
  }
  expect_under_envelope(shaped);
  for (double deg = shaped.first_null_deg(); deg < 10.0; deg += 0.01) {
    ASSERT_LE(shaped.gain_dbi(rad(deg)), gmax + shaped.first_sidelobe().level_db + 0.05) << deg << " deg";  // + the floor
  }
  p.f699_margin_db = -1.0;
  EXPECT_THROW(AntennaPattern(p, kFrequencyHz), std::invalid_argument);
}

TEST(AntennaPattern, UniformIlluminationHasTheHighSidelobe) {
  const AntennaPattern a(dish(0.3, 0), kFrequencyHz);
  EXPECT_NEAR(a.first_sidelobe().level_db, -17.6, 0.1);
}

TEST(AntennaPattern, RejectsNonPhysicalParams) {
  EXPECT_THROW(AntennaPattern(dish(0.0, 1), kFrequencyHz), std::invalid_argument);
  EXPECT_THROW(AntennaPattern(dish(0.3, 4), kFrequencyHz), std::invalid_argument);
  EXPECT_THROW(AntennaPattern(dish(0.3, -1), kFrequencyHz), std::invalid_argument);
  AntennaParams p;
  p.efficiency = 1.2;
  EXPECT_THROW(AntennaPattern(p, kFrequencyHz), std::invalid_argument);
  EXPECT_THROW(AntennaPattern(AntennaParams{}, 0.0), std::invalid_argument);
  // 1 cm at 38.5 GHz: D/lambda 1.3, no sidelobe in front of the dish.
  EXPECT_THROW(AntennaPattern(dish(0.01, 1), kFrequencyHz), std::invalid_argument);
}

}  // namespace
}  // namespace aa::plant
