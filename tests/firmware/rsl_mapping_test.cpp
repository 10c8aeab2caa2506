// The RSL ADC mapping the firmware is configured with (aa/hal/rsl_adc.hpp,
// RslMonitor::Config::adc): real ODU test ports round-trip a level within half
// a code, an inverted slope keeps the rail semantics, an attenuator switch is
// not a step, and a mapping the firmware cannot serve names its field.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "aa/fw/rsl_monitor.hpp"
#include "aa/ground/reason_text.hpp"

namespace {

namespace hal = aa::hal;
using aa::fw::port_cdbm_from_code;
using aa::fw::RslMonitor;
using aa::fw::RslStatus;

struct Vendor {
  const char* name;
  hal::RslAdcMapping mapping;
};

// From the vendors' manuals (physics.md section 7), on a 12-bit ADC whose full
// scale takes the port's useful span: zero = the level at 0 V (ref - V_ref / slope).
hal::RslAdcMapping mapping(uint32_t full_scale_mv, int32_t slope_uv_per_db, int32_t zero_cdbm) {
  hal::RslAdcMapping m;
  m.full_scale_uv = full_scale_mv * 1000;
  m.slope_uv_per_db = slope_uv_per_db;
  m.zero_cdbm = zero_cdbm;
  return m;
}

std::vector<Vendor> vendors() {
  hal::RslAdcMapping harris = mapping(5000, 100'000, -7'000);  // 100 mV/dB, 0 V at -70 dBm (5 V: up to -20 dBm)
  harris.attenuator_cdb = 1000;                                  // 10 dB, in above -21, out below -29 dBm
  harris.attenuator_on_cdbm = -2100;
  harris.attenuator_off_cdbm = -2900;
  return {
      {"SIAE ALFOplus 0.117 V/dB, 0 V at -60 dBm", mapping(5000, 117'000, -6'000)},
      {"Alcatel ODU300 25 mV/dB inverted, 0.25 V at -10 dBm", mapping(2500, -25'000, 0)},
      {"DragonWave 1 mV/dB", mapping(2500, 1'000, -11'000)},
      {"Exalt 10 mV/dB", mapping(2500, 10'000, -11'000)},
      {"Harris 100 mV/dB", harris},
      {"default 25 mV/dB", hal::RslAdcMapping{}},
  };
}

// The code an ideal ADC reads at the port level, from the mapping in doubles.
uint16_t ideal_code(const hal::RslAdcMapping& m, double port_cdbm) {
  const double volts = m.slope_uv_per_db * 1e-6 * (port_cdbm - m.zero_cdbm) / 100.0;
  const double code = std::round(volts / (m.full_scale_uv * 1e-6) * m.code_max());
  return static_cast<uint16_t>(std::clamp(code, 0.0, static_cast<double>(m.code_max())));
}

// Half a code's resolution, cdB.
double half_code_cdb(const hal::RslAdcMapping& m) {
  return 0.5 * m.full_scale_uv * 100.0 / (std::abs(m.slope_uv_per_db) * m.code_max());
}

TEST(RslMapping, AlcatelZeroIsTheLevelAtZeroVolts) {
  // 0.25 V at -10 dBm falling 25 mV/dB: 0 V 10 dB higher, at 0 dBm.
  const hal::RslAdcMapping m = vendors()[1].mapping;
  EXPECT_EQ(m.zero_cdbm, 0);
  EXPECT_EQ(ideal_code(m, -2000), 819);  // 0.5 V of 2.5 V
  EXPECT_EQ(port_cdbm_from_code(819, m), -2000);
}

TEST(RslMapping, EachVendorRoundTripsALevelWithinHalfACode) {
  for (const Vendor& v : vendors()) {
    const hal::RslAdcMapping& m = v.mapping;
    ASSERT_TRUE(RslMonitor::check_config([&] {
                  RslMonitor::Config c;
                  c.adc = m;
                  c.expected_rsl_cdbm = (RslMonitor::range_low_cdbm(m) + RslMonitor::range_high_cdbm(m) - m.attenuator_cdb) / 2;
                  return c;
                }())
                    .ok())
        << v.name;
    const int32_t low = RslMonitor::range_low_cdbm(m);
    const int32_t high = RslMonitor::range_high_cdbm(m) - m.attenuator_cdb;
    int checked = 0;
    // Every 0.37 dB inside the rails (not on them: a rail is a bound, not a level).
    for (double level = low + 2 * half_code_cdb(m) + 1; level < high - 2 * half_code_cdb(m) - 1; level += 37.0) {
      const int32_t back = port_cdbm_from_code(ideal_code(m, level), m);
      EXPECT_LE(std::abs(back - level), half_code_cdb(m) + 0.5) << v.name << " at " << level / 100 << " dBm";
      ++checked;
    }
    EXPECT_GT(checked, 50) << v.name;
  }
}

TEST(RslMapping, TheDefaultIsTodaysCodeMapping) {
  const hal::RslAdcMapping m{};
  for (uint32_t code = 0; code <= hal::kRslAdcCodeMax; ++code) {
    const auto c = static_cast<uint16_t>(code);
    // rsl = -11000 + round(code * 10000 / 4095), as before the mapping was configurable.
    ASSERT_EQ(port_cdbm_from_code(c, m), -11000 + static_cast<int32_t>((code * 10000 + 2047) / 4095)) << code;
  }
  EXPECT_EQ(RslMonitor::range_low_cdbm(m), -11000);
  EXPECT_EQ(RslMonitor::range_high_cdbm(m), -1000);
}

TEST(RslMapping, AnInvertedSlopeReadsFallingCodesAndKeepsTheRailsMeaning) {
  RslMonitor monitor;
  RslMonitor::Config c;
  c.adc = vendors()[1].mapping;  // -25 mV/dB, 0 V at 0 dBm: code 4095 at -100 dBm
  c.expected_rsl_cdbm = -4000;
  ASSERT_EQ(monitor.configure(c), hal::Status::ok);
  EXPECT_EQ(RslMonitor::range_low_cdbm(c.adc), -10000);
  EXPECT_EQ(RslMonitor::range_high_cdbm(c.adc), 0);
  for (uint16_t code = 1; code <= 4095; ++code) {
    ASSERT_LE(port_cdbm_from_code(code, c.adc), port_cdbm_from_code(static_cast<uint16_t>(code - 1), c.adc));
  }
  uint32_t seq = 0;
  monitor.update({ideal_code(c.adc, -4000), ++seq}, hal::Status::ok);
  EXPECT_EQ(monitor.status(), RslStatus::ok);
  EXPECT_NEAR(monitor.latest_cdbm(), -4000, half_code_cdb(c.adc) + 0.5);
  monitor.update({4095, ++seq}, hal::Status::ok);  // the top code: the bottom of the range
  EXPECT_EQ(monitor.status(), RslStatus::rail_low);
  EXPECT_EQ(monitor.latest_cdbm(), -10000);
  monitor.update({0, ++seq}, hal::Status::ok);
  EXPECT_EQ(monitor.status(), RslStatus::rail_high);
  EXPECT_EQ(monitor.latest_cdbm(), 0);
}

// The ODU's attenuator with its hysteresis, as the test's own model.
struct Odu {
  hal::RslAdcMapping m;
  bool in = false;
  uint16_t code(double level_cdbm) {
    if (level_cdbm > m.attenuator_on_cdbm) in = true;
    if (level_cdbm < m.attenuator_off_cdbm) in = false;
    return ideal_code(m, level_cdbm - (in ? m.attenuator_cdb : 0));
  }
};

TEST(RslMapping, AnAttenuatorSwitchDoesNotLookLikeAStep) {
  for (const double noise_cdb : {0.0, 30.0, 100.0}) {
    const hal::RslAdcMapping m = vendors()[4].mapping;  // Harris: 10 dB in above -21, out below -29 dBm
    RslMonitor monitor;
    RslMonitor::Config c;
    c.adc = m;
    c.expected_rsl_cdbm = -3500;
    ASSERT_EQ(monitor.configure(c), hal::Status::ok);
    Odu odu{m};
    std::mt19937_64 rng(7);
    std::normal_distribution<double> noise(0.0, noise_cdb);
    uint32_t seq = 0;
    int switches = 0;
    bool was_in = false;
    int32_t previous_filtered = 0;
    // -35 dBm up to -15 dBm and back, 0.02 dB per sample, through both switch levels twice.
    for (int cycle = 0; cycle < 2; ++cycle) {
      for (int i = 0; i <= 2000; ++i) {
        const double level = -3500 + 2000 * (i <= 1000 ? i : 2000 - i) / 1000.0 + noise(rng);
        monitor.update({odu.code(level), ++seq}, hal::Status::ok);
        switches += odu.in != was_in ? 1 : 0;
        was_in = odu.in;
        ASSERT_EQ(monitor.attenuator_in(), odu.in) << "noise " << noise_cdb << " sample " << i << " at " << level;
        EXPECT_LE(std::abs(monitor.latest_cdbm() - level), half_code_cdb(m) + 0.5);
        // The filtered level never moves by anything like the 10 dB step.
        if (seq > 1) {
          EXPECT_LE(std::abs(monitor.filtered_cdbm() - previous_filtered), 3 * noise_cdb / 4 + 10);
        }
        previous_filtered = monitor.filtered_cdbm();
      }
    }
    EXPECT_GE(switches, 4) << noise_cdb;
    EXPECT_FALSE(monitor.alarm());
  }
}

TEST(RslMapping, AMappingTheFirmwareCannotServeNamesItsField) {
  const auto refusal = [](auto change) {
    RslMonitor::Config c;
    change(c);
    const aa::fw::ConfigError e = RslMonitor::check_config(c);
    return std::string(e.ok() ? "ok" : aa::fw::reason_text(e.field));
  };
  EXPECT_EQ(refusal([](RslMonitor::Config&) {}), "ok");
  EXPECT_EQ(refusal([](RslMonitor::Config& c) { c.adc.slope_uv_per_db = -999; }), "adc.slope_uv_per_db");
  EXPECT_EQ(refusal([](RslMonitor::Config& c) { c.adc.bits = 17; }), "adc.bits");
  EXPECT_EQ(refusal([](RslMonitor::Config& c) {
              c.adc.attenuator_cdb = 1000;
              c.adc.attenuator_off_cdbm = c.adc.attenuator_on_cdbm;
            }),
            "adc.attenuator_off_cdbm");
  // SIAE's port on a 2.5 V ADC covers -60 .. -38.6 dBm: a plan at -70 dBm is out of it.
  EXPECT_EQ(refusal([](RslMonitor::Config& c) {
              c.adc = mapping(2500, 117'000, -6'000);
              c.expected_rsl_cdbm = -7000;
            }),
            "expected_rsl_cdbm");
  const auto siae_with_plan = [](int32_t expected_cdbm) {
    RslMonitor::Config c;
    c.adc = mapping(2500, 117'000, -6'000);
    c.expected_rsl_cdbm = expected_cdbm;
    return RslMonitor::check_config(c);
  };
  EXPECT_EQ(siae_with_plan(-7000).value, -7000);
  EXPECT_EQ(siae_with_plan(-7000).limit, -6000);  // the bottom rail
  // Inside the span, but the threshold (expected - 3 dB) must lie above the bottom rail.
  EXPECT_EQ(siae_with_plan(-5800).limit, -6000 + 300 + 1);
  EXPECT_TRUE(siae_with_plan(-5699).ok());
}

}  // namespace
