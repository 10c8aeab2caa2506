// Scenario loading: defaults, overrides, and one-line errors naming file, line and key.
#include "aa/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <set>

#include "aa/sim/keys.hpp"

namespace aa::sim {
namespace {

std::string error_of(const std::string& text) {
  try {
    validate(parse_scenario(text, "bad.toml"));
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, DefaultScenarioLoadsAndValidates) {
  const auto config = parse_scenario(default_scenario_toml(), "default");
  EXPECT_NO_THROW(validate(config));
  EXPECT_FALSE(config.events.empty());
  EXPECT_DOUBLE_EQ(config.link.frequency_ghz, 38.5);
  EXPECT_DOUBLE_EQ(config.link.local_antenna.diameter_m, 0.3);
}

TEST(Scenario, FarEndKeysAndFarSlip) {
  const auto config = parse_scenario(
      "[link]\nfar_taper_p = 2\nfar_pointing_az_deg = 0.25\nfar_pointing_el_deg = -0.5\n"
      "[[event]]\nt_s = 3\nkind = \"far_slip\"\naz_deg = 1.5\n",
      "far.toml");
  EXPECT_NO_THROW(validate(config));
  EXPECT_EQ(config.link.remote_antenna.taper_p, 2);
  EXPECT_DOUBLE_EQ(config.link.far_pointing_az_deg, 0.25);
  EXPECT_DOUBLE_EQ(config.link.far_pointing_el_deg, -0.5);
  ASSERT_EQ(config.events.size(), 1u);
  EXPECT_EQ(config.events[0].kind, EventKind::far_slip);
  EXPECT_DOUBLE_EQ(config.events[0].az_deg, 1.5);
  // A far dish outside the served sizes names its key and the range.
  EXPECT_EQ(error_of("[link]\nfar_diameter_m = 0.05\n"), "bad.toml:2: link.far_diameter_m: 0.05 is out of range [0.2, 1.8] m");
}

TEST(Scenario, TablesSetTheirFields) {
  const auto config = parse_scenario(R"(
[sim]
duration_s = 12.5
seed = 7
[link]
distance_km = 3
polarization = "V"
[antenna]
diameter_m = 0.6
[motors.h]
jl_kgm2 = 0.5
[[event]]
t_s = 1
kind = "drift"
az_dps = 0.01
duration_s = 5
[[drive]]
t_s = 0.5
axis = "el"
volts = -3.6
)", "ok.toml");
  EXPECT_DOUBLE_EQ(config.sim.duration_s, 12.5);
  EXPECT_EQ(config.sim.seed, 7u);
  EXPECT_DOUBLE_EQ(config.link.distance_km, 3.0);
  EXPECT_EQ(config.link.polarization, plant::Polarization::vertical);
  EXPECT_DOUBLE_EQ(config.link.local_antenna.diameter_m, 0.6);
  EXPECT_DOUBLE_EQ(config.motor_h.jl_kgm2, 0.5);
  ASSERT_EQ(config.events.size(), 1u);
  EXPECT_EQ(config.events[0].kind, EventKind::drift);
  EXPECT_DOUBLE_EQ(config.events[0].az_dps, 0.01);
  ASSERT_EQ(config.drives.size(), 1u);
  EXPECT_EQ(config.drives[0].axis, DriveAxis::el);
  EXPECT_DOUBLE_EQ(config.drives[0].volts, -3.6);
}

TEST(Scenario, UnknownKeyNamesFileLineAndKey) {
  EXPECT_EQ(error_of("[link]\ndistance_km = 2\ncolour = 3\n"),
            "bad.toml:3: link.colour: unknown key (aa-sim --list-keys lists them)");
  EXPECT_EQ(error_of("[lnk]\nx = 1\n"), "bad.toml:1: lnk: unknown table");
}

TEST(Scenario, WrongTypeIsAnError) {
  EXPECT_EQ(error_of("[link]\ndistance_km = \"far\"\n"),
            "bad.toml:2: link.distance_km: expected a number [km], got a string");
  EXPECT_EQ(error_of("[link]\npolarization = 3\n"),
            "bad.toml:2: link.polarization: expected a string (H | V), got a number");
  EXPECT_EQ(error_of("[sim]\nseed = 1.5\n"), "bad.toml:2: sim.seed: 1.5 is not an integer in [0, 9e+15]");
}

TEST(Scenario, OutOfRangeValuesAreErrors) {
  EXPECT_EQ(error_of("[link]\ndistance_km = -2\n"),
            "bad.toml:2: link.distance_km: -2 is out of range [0.5, 200] km");
  EXPECT_NE(error_of("[rsl]\nnoise_db_rms = nan\n").find("must be finite"), std::string::npos);
}

TEST(Scenario, EventErrors) {
  EXPECT_EQ(error_of("[sim]\nduration_s = 10\n[[event]]\nt_s = 20\nkind = \"slip\"\naz_deg = 1\n"),
            "bad.toml:3: event.t_s: 20 s is after the end of the run (sim.duration_s = 10 s from bad.toml:2)");
  EXPECT_EQ(error_of("[[event]]\nt_s = 1\nkind = \"quake\"\n"),
            "bad.toml:3: event.kind: 'quake' is not one of slip | far_slip | drift | wind | rain | power_loss | fault");
  EXPECT_EQ(error_of("[[event]]\nt_s = 1\nkind = \"slip\"\nrate_mm_h = 3\n"),
            "bad.toml:4: event.slip.rate_mm_h: unknown key");
  EXPECT_EQ(error_of("[[event]]\nt_s = 1\nkind = \"rain\"\nrate_mm_h = 3\n"),
            "bad.toml:1: event.rain.duration_s: missing (required)");
  EXPECT_EQ(error_of("[[event]]\nkind = \"slip\"\n"), "bad.toml:1: event.t_s: missing (required)");
  EXPECT_EQ(error_of("[[drive]]\nt_s = 0\naxis = \"el\"\nvolts = 9\n"),
            "bad.toml:1: drive.volts: 9 V exceeds the supply motors.supply_v = 7.2 V by default");
}

TEST(Scenario, FaultEventsAreParsedAndBadOnesNameTheLine) {
  const auto config = aa::sim::parse_scenario(
      "[[event]]\nt_s = 1\nkind = \"fault\"\nfault = \"encoder\"\naxis = \"el\"\nmode = \"reversed\"\nduration_s = 2\n", "ok.toml");
  ASSERT_EQ(config.events.size(), 1u);
  EXPECT_EQ(config.events[0].kind, aa::sim::EventKind::fault);
  EXPECT_EQ(config.events[0].fault, aa::sim::FaultType::encoder);
  EXPECT_EQ(config.events[0].mode, aa::sim::FaultMode::reversed);
  EXPECT_EQ(config.events[0].axis, 1);
  EXPECT_DOUBLE_EQ(config.events[0].duration_s, 2.0);
  const std::string head = "[[event]]\nt_s = 1\nkind = \"fault\"\nduration_s = 1\n";
  EXPECT_EQ(error_of(head + "fault = \"fire\"\n"),
            "bad.toml:5: event.fault.fault: 'fire' is not one of stall | encoder | limit_switch | relay | rsl_sensor | brownout | overrun");
  EXPECT_EQ(error_of(head + "fault = \"encoder\"\n"),
            "bad.toml:1: event.fault.mode: missing (required for 'encoder': frozen | jump | reversed)");
  EXPECT_EQ(error_of(head + "fault = \"relay\"\nmode = \"melted\"\n"),
            "bad.toml:6: event.fault.mode: 'melted' is not one of welded | open (fault 'relay')");
  EXPECT_EQ(error_of(head + "fault = \"stall\"\nmode = \"stuck\"\n"), "bad.toml:6: event.fault.mode: fault 'stall' takes no mode");
  EXPECT_EQ(error_of(head + "fault = \"brownout\"\naxis = \"el\"\n"), "bad.toml:6: event.fault.axis: fault 'brownout' takes no axis");
  EXPECT_EQ(error_of(head + "fault = \"stall\"\naxis = \"x\"\n"), "bad.toml:6: event.fault.axis: 'x' is not one of az | el | q1 | q2");
  EXPECT_EQ(error_of("[[event]]\nt_s = 1\nkind = \"fault\"\nfault = \"stall\"\n"), "bad.toml:1: event.fault.duration_s: missing (required)");
}

TEST(Scenario, SyntaxErrorNamesTheLine) {
  const std::string message = error_of("[sim]\nduration_s = = 3\n");
  EXPECT_EQ(message.rfind("bad.toml:2: TOML syntax:", 0), 0u) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
}

// Found by scenario_fuzz: a value or key echoed in the message broke it over two lines.
TEST(Scenario, EchoedControlCharactersAreEscaped) {
  EXPECT_EQ(error_of("[[event]]\nt_s = 1\nkind = \"w\\nd\"\n"),
            "bad.toml:3: event.kind: 'w\\x0ad' is not one of slip | far_slip | drift | wind | rain | power_loss | fault");
  EXPECT_EQ(error_of("[sim]\n\"a\\tb\" = 1\n"), "bad.toml:2: sim.a\\x09b: unknown key (aa-sim --list-keys lists them)");
}

TEST(Scenario, SetOverridesAnyKey) {
  auto config = parse_scenario("", "empty");
  apply_override(config, "antenna.diameter_m=0.6");
  apply_override(config, "link.polarization=V");
  apply_override(config, "sim.seed=42");
  EXPECT_DOUBLE_EQ(config.link.local_antenna.diameter_m, 0.6);
  EXPECT_EQ(config.link.polarization, plant::Polarization::vertical);
  EXPECT_EQ(config.sim.seed, 42u);
  EXPECT_THROW(apply_override(config, "antenna.diameter=0.6"), ScenarioError);
  EXPECT_THROW(apply_override(config, "antenna.diameter_m"), ScenarioError);
  EXPECT_THROW(apply_override(config, "antenna.diameter_m=-1"), ScenarioError);
  EXPECT_DOUBLE_EQ(config.link.local_antenna.diameter_m, 0.6);  // a rejected value changes nothing
}

TEST(Scenario, StepMustDivideTheFirmwareTick) {
  EXPECT_EQ(error_of("[sim]\nstep_s = 0.0003\n"),
            "bad.toml:2: sim.step_s: 0.0003 does not divide the 1 ms firmware tick");
  EXPECT_EQ(error_of("[sim]\nstep_s = 0.00025\n"), "");
}

// Issue 10: a check across keys names the line of the key set last, and where the other one came from.
TEST(Scenario, CrossFieldErrorsNameTheLineOfTheKeySetLast) {
  EXPECT_EQ(error_of("[mount]\nhard_stop_deg = 3\nlimit_switch_deg = 2\nsoft_limit_deg = 1\nq1_init_deg = 45\n"),
            "bad.toml:5: mount.q1_init_deg: mount.q1_init_deg = 45 deg must be inside the hard stops at +/- "
            "mount.hard_stop_deg = 3 deg (mount.hard_stop_deg from bad.toml:2)");
  EXPECT_EQ(error_of("[mount]\nlimit_switch_deg = 40\n"),
            "bad.toml:2: mount.limit_switch_deg: mount.soft_limit_deg = 44 deg must be inside mount.limit_switch_deg = 40 deg "
            "(mount.soft_limit_deg by default)");
  // An override comes after every line of the file.
  auto config = parse_scenario("[mount]\nq2_init_deg = -40\n", "m.toml");
  apply_override(config, "mount.hard_stop_deg=39");
  apply_override(config, "mount.limit_switch_deg=38");
  apply_override(config, "mount.soft_limit_deg=37");
  try {
    validate(config);
    FAIL() << "validated";
  } catch (const ScenarioError& e) {
    EXPECT_STREQ(e.what(), "--set mount.hard_stop_deg=39: mount.hard_stop_deg: mount.q2_init_deg = -40 deg must be inside "
                           "the hard stops at +/- mount.hard_stop_deg = 39 deg (mount.q2_init_deg from m.toml:2)");
  }
  // Inside the stops, past the limit switch: a start the plant can have.
  EXPECT_EQ(error_of("[mount]\nq1_init_deg = 45\n"), "");
}

TEST(Scenario, TableGivenAsSomethingElse) {
  EXPECT_EQ(error_of("sim = [1, 2]\n"), "bad.toml:1: sim: expected a table ([sim]), got an array");
  EXPECT_EQ(error_of("motors = 3\n"), "bad.toml:1: motors: expected a table ([motors]), got a number");
}

TEST(Scenario, EchoedValuesAndKeysAreCut) {
  const std::string big(1 << 20, 'x');
  EXPECT_EQ(error_of("[link]\npolarization = \"" + big + "\"\n"),
            "bad.toml:2: link.polarization: '" + std::string(64, 'x') + "... (1048576 bytes)' is not one of H | V");
  EXPECT_LT(error_of("[sim]\n" + big + " = 1\n").size(), 200u);
}

TEST(Scenario, ValuesFromOptionsAreCheckedAsTheKey) {
  auto config = parse_scenario("", "empty");
  const auto error = [&](const std::string& key, const std::string& text) {
    try {
      apply_value(config, key, text, "--opt " + text);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error("sim.duration_s", "nan"), "--opt nan: sim.duration_s: value must be finite");
  EXPECT_EQ(error("sim.duration_s", "1e300"), "--opt 1e300: sim.duration_s: 1e+300 is out of range [0.01, 604800] s");
  EXPECT_EQ(error("sim.seed", "-1"), "--opt -1: sim.seed: -1 is not an integer in [0, 9e+15]");
  EXPECT_EQ(error("sim.seed", "99999999999999999999999").rfind("--opt 99999999999999999999999: sim.seed: '99999999999999999999999' is not a value: ", 0), 0u);
  EXPECT_EQ(error("sim.seed", "9000000000000000"), "");
  EXPECT_EQ(config.sim.seed, kMaxSeed);
  EXPECT_EQ(error("link.polarization", "V"), "");  // a bare word is a string
}

TEST(Scenario, UnreadableFileIsAnError) {
  try {
    load_scenario_file("/proc/self/mem");
    FAIL() << "read";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("/proc/self/mem: cannot read the scenario file: ", 0), 0u) << e.what();
  }
}

TEST(Scenario, EveryKeyIsListedOnceWithUnitAndMeaning) {
  std::set<std::string> seen;
  for (const auto& doc : list_keys()) {
    EXPECT_TRUE(seen.insert(doc.key).second) << doc.key;
    EXPECT_FALSE(doc.unit.empty()) << doc.key;
    EXPECT_FALSE(doc.meaning.empty()) << doc.key;
  }
  for (const char* key : {"sim.duration_s", "link.distance_km", "antenna.diameter_m", "rsl.noise_db_rms",
                          "motors.h.jl_kgm2", "encoders.v_counts_per_rev", "relay.operate_s",
                          "event.wind.gust_rate_per_min", "drive.volts"}) {
    EXPECT_TRUE(seen.count(key)) << key;
  }
  // Every scalar key listed is accepted by --set with its own default.
  auto config = parse_scenario("", "empty");
  for (const auto& doc : list_keys()) {
    if (doc.key.rfind("event.", 0) == 0 || doc.key.rfind("drive.", 0) == 0 || doc.key.rfind("command.", 0) == 0) continue;
    EXPECT_NO_THROW(apply_override(config, doc.key + "=" + doc.default_text)) << doc.key;
  }
}

}  // namespace
}  // namespace aa::sim
