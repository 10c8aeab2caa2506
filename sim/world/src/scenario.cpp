#include "aa/sim/scenario.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <toml++/toml.h>

#include "aa/fw/params.hpp"
#include "aa/ground/reason_text.hpp"
#include "aa/sim/keys.hpp"
#include "aa/sim/printable.hpp"

namespace aa::sim {
namespace {

// Where a value came from: "file.toml:12" or "--set".
struct Where {
  std::string origin;
};

Where where_of(const std::string& source, const toml::node& node) {
  return {source + ":" + std::to_string(node.source().begin.line)};
}

// The message stays one short line whatever the file holds: what it echoes
// is made printable, and a key is cut (values are cut where they are quoted).
constexpr std::size_t kKeyEcho = 96;

[[noreturn]] void fail(const Where& where, const std::string& key, const std::string& message) {
  throw ScenarioError(printable(where.origin + ": " + echo(key, kKeyEcho) + ": " + message));
}

std::string format_number(double value) {
  std::ostringstream out;
  out.precision(8);
  out << value;
  return out.str();
}

std::string type_name(const toml::node& node) {
  if (node.is_string()) return "a string";
  if (node.is_boolean()) return "a boolean";
  if (node.is_table()) return "a table";
  if (node.is_array()) return "an array";
  if (node.is_date_time() || node.is_date() || node.is_time()) return "a date/time";
  return "a number";
}

double read_number(const toml::node& node, const Where& where, const std::string& key, double lo,
                   double hi, const std::string& unit) {
  std::optional<double> value;
  if (auto i = node.as_integer()) value = static_cast<double>(i->get());
  if (auto f = node.as_floating_point()) value = f->get();
  if (!value) fail(where, key, "expected a number [" + unit + "], got " + type_name(node));
  if (!std::isfinite(*value)) fail(where, key, "value must be finite");
  if (*value < lo || *value > hi) {
    fail(where, key,
         format_number(*value) + " is out of range [" + format_number(lo) + ", " +
             format_number(hi) + "] " + unit);
  }
  return *value;
}

// A scalar key bound to a field of a ScenarioConfig.
struct KeyBinding {
  std::string key;
  std::string unit;
  std::string meaning;
  std::function<void(const toml::node&, const Where&)> assign;
  std::function<std::string()> text;
};

template <typename T>
KeyBinding number(std::string key, T& field, double lo, double hi, std::string unit,
                  std::string meaning) {
  const char* kind = std::is_integral_v<T> ? ", integer" : "";
  KeyBinding b{key, unit, meaning + " (" + format_number(lo) + " .. " + format_number(hi) + kind + ")", nullptr, nullptr};
  b.assign = [&field, key, lo, hi, unit](const toml::node& node, const Where& where) {
    if constexpr (std::is_integral_v<T>) {
      // Both a fraction and a value out of range get the listing's words: an integer in the range.
      const double value = read_number(node, where, key, -HUGE_VAL, HUGE_VAL, unit);
      if (value != std::floor(value) || value < lo || value > hi) {
        fail(where, key,
             format_number(value) + " is not an integer in [" + format_number(lo) + ", " + format_number(hi) + "]" +
                 (unit == "-" ? "" : " " + unit));
      }
      field = static_cast<T>(value);
    } else {
      field = read_number(node, where, key, lo, hi, unit);
    }
  };
  b.text = [&field] { return format_number(static_cast<double>(field)); };
  return b;
}

// A number of either sign whose magnitude lies in [min_magnitude, max_magnitude].
KeyBinding signed_number(std::string key, double& field, double min_magnitude, double max_magnitude, std::string unit,
                         std::string meaning) {
  KeyBinding b = number(key, field, -max_magnitude, max_magnitude, unit, meaning);
  b.meaning = meaning + " (" + format_number(-max_magnitude) + " .. " + format_number(max_magnitude) + ", |x| >= " +
              format_number(min_magnitude) + ")";
  b.assign = [&field, key, min_magnitude, max_magnitude, unit](const toml::node& node, const Where& where) {
    const double value = read_number(node, where, key, -max_magnitude, max_magnitude, unit);
    if (std::abs(value) < min_magnitude) {
      fail(where, key, format_number(value) + " is smaller in magnitude than " + format_number(min_magnitude) + " " + unit);
    }
    field = value;
  };
  return b;
}

template <typename E>
KeyBinding choice(std::string key, E& field, std::vector<std::pair<std::string, E>> names,
                  std::string meaning) {
  std::string allowed;
  for (const auto& [name, value] : names) allowed += (allowed.empty() ? "" : " | ") + name;
  KeyBinding b{key, "-", meaning + " (" + allowed + ")", nullptr, nullptr};
  b.assign = [&field, key, names, allowed](const toml::node& node, const Where& where) {
    const auto* s = node.as_string();
    if (s == nullptr) fail(where, key, "expected a string (" + allowed + "), got " + type_name(node));
    for (const auto& [name, value] : names) {
      if (s->get() == name) {
        field = value;
        return;
      }
    }
    fail(where, key, "'" + echo(s->get()) + "' is not one of " + allowed);
  };
  b.text = [&field, names] {
    for (const auto& [name, value] : names) {
      if (value == field) return name;
    }
    return std::string("?");
  };
  return b;
}

void add_motor_keys(std::vector<KeyBinding>& keys, const std::string& p, plant::MotorParams& m) {
  keys.push_back(number(p + ".ja_kgm2", m.ja_kgm2, 1e-4, 100, "kg m^2", "armature inertia Ja"));
  keys.push_back(number(p + ".da_nms", m.da_nms_per_rad, 0, 100, "N m s/rad", "armature damping Da"));
  keys.push_back(number(p + ".jl_kgm2", m.jl_kgm2, 0, 1000, "kg m^2", "load inertia share JL per motor"));
  keys.push_back(number(p + ".dl_nms", m.dl_nms_per_rad, 0, 1000, "N m s/rad", "load damping share DL per motor"));
  keys.push_back(number(p + ".gear_motor_teeth", m.gear_motor_teeth, 1, 10000, "teeth", "gear on the motor side (N1, N5)"));
  keys.push_back(number(p + ".gear_load_teeth", m.gear_load_teeth, 1, 10000, "teeth", "gear on the load side (N2, N6)"));
  keys.push_back(number(p + ".kt_over_ra", m.kt_over_ra_nm_per_v, 1e-5, 10, "N m/V", "torque constant over armature resistance"));
  keys.push_back(number(p + ".kb_vs", m.kb_vs_per_rad, 1e-4, 10, "V s/rad", "back-emf constant (= Kt in SI)"));
  keys.push_back(number(p + ".motors", m.motors_in_parallel, 1, 4, "count", "motors in parallel on this axis"));
  keys.push_back(number(p + ".brake_torque_nm", m.brake_torque_nm, 0, 100, "N m", "power-off holding brake torque per motor shaft (0: none)"));
  keys.push_back(number(p + ".brake_engage_s", m.brake_engage_s, 0, 1, "s", "brake engages this long after its coil loses power"));
}

std::vector<KeyBinding> bindings(ScenarioConfig& c) {
  std::vector<KeyBinding> k;
  k.push_back(number("sim.duration_s", c.sim.duration_s, 0.01, 7 * 86400.0, "s", "simulated time to run"));
  k.push_back(number("sim.step_s", c.sim.step_s, 1e-5, 1e-3, "s", "plant step; must divide the 1 ms firmware tick"));
  k.push_back(number("sim.seed", c.sim.seed, 0, static_cast<double>(kMaxSeed), "-", "seed of every random process"));
  k.push_back(number("sim.telemetry_hz", c.sim.telemetry_hz, 0.1, 1000, "Hz", "plant-truth rate on LCM and in the log"));

  k.push_back(number("link.frequency_ghz", c.link.frequency_ghz, 6, 100, "GHz", "carrier frequency (below 6 GHz a 0.2 m dish is no beam)"));
  k.push_back(number("link.distance_km", c.link.distance_km, 0.5, 200, "km", "hop length (shorter: the planned RSL overloads the reading)"));
  k.push_back(number("link.tx_power_dbm", c.link.tx_power_dbm, -30, 40, "dBm", "far-end transmit power"));
  k.push_back(number("link.far_diameter_m", c.link.remote_antenna.diameter_m, 0.2, 1.8, "m", "far-end dish diameter"));
  k.push_back(number("link.far_efficiency", c.link.remote_antenna.efficiency, 0.05, 1, "-", "far-end aperture efficiency"));
  k.push_back(number("link.far_taper_p", c.link.remote_antenna.taper_p, 0, 3, "-", "far-end illumination (1 - r^2)^p"));
  k.push_back(number("link.far_pointing_az_deg", c.link.far_pointing_az_deg, -30, 30, "deg", "far dish's pointing error at start, about its vertical"));
  k.push_back(number("link.far_pointing_el_deg", c.link.far_pointing_el_deg, -30, 30, "deg", "far dish's pointing error at start, about its horizontal"));
  k.push_back(number("link.gas_loss_db_per_km", c.link.gas_loss_db_per_km, 0, 20, "dB/km", "gaseous absorption (ITU-R P.676)"));
  k.push_back(number("link.misc_loss_db", c.link.misc_loss_db, 0, 30, "dB", "radome, connectors, branching"));
  k.push_back(choice("link.polarization", c.link.polarization,
                     {{"H", plant::Polarization::horizontal}, {"V", plant::Polarization::vertical}},
                     "polarization, selects the P.838 coefficients"));
  k.push_back(number("link.rain_k_h", c.link.rain_h.k, 1e-6, 10, "-", "ITU-R P.838-3 k, horizontal"));
  k.push_back(number("link.rain_alpha_h", c.link.rain_h.alpha, 0.1, 2, "-", "ITU-R P.838-3 alpha, horizontal"));
  k.push_back(number("link.rain_k_v", c.link.rain_v.k, 1e-6, 10, "-", "ITU-R P.838-3 k, vertical"));
  k.push_back(number("link.rain_alpha_v", c.link.rain_v.alpha, 0.1, 2, "-", "ITU-R P.838-3 alpha, vertical"));
  k.push_back(number("link.rx_threshold_dbm", c.link.rx_threshold_dbm, -120, -20, "dBm", "receiver threshold, BER 1e-6"));

  k.push_back(number("antenna.diameter_m", c.link.local_antenna.diameter_m, 0.2, 1.8, "m", "our dish diameter"));
  k.push_back(number("antenna.efficiency", c.link.local_antenna.efficiency, 0.05, 1, "-", "aperture efficiency"));
  k.push_back(number("antenna.taper_p", c.link.local_antenna.taper_p, 0, 3, "-", "illumination (1 - r^2)^p"));
  k.push_back(number("antenna.scatter_floor_dbi", c.link.local_antenna.scatter_floor_dbi, -60, 10, "dBi", "scatter level that fills the nulls"));
  k.push_back(choice("antenna.far_sidelobes", c.link.local_antenna.far_sidelobes,
                     {{"aperture", plant::AntennaParams::FarSidelobes::aperture}, {"f699", plant::AntennaParams::FarSidelobes::f699}},
                     "far sidelobes: the aperture's own, or its rings under ITU-R F.699 less f699_margin_db"));
  k.push_back(number("antenna.f699_margin_db", c.link.local_antenna.f699_margin_db, 0, 40, "dB", "with far_sidelobes = f699: how far below the F.699 envelope"));

  k.push_back(number("rsl.agc_tau_s", c.rsl.agc_tau_s, 0, 2, "s", "AGC detector time constant (its lag + half an update period <= 2.55 s)"));
  k.push_back(number("rsl.noise_db_rms", c.rsl.noise_db_rms, 0, 10, "dB", "reading noise per update"));
  k.push_back(number("rsl.resolution_db", c.rsl.resolution_db, 0.001, 5, "dB", "reading resolution"));
  k.push_back(number("rsl.offset_db", c.rsl.offset_db, -10, 10, "dB", "static error of the reading"));
  k.push_back(number("rsl.min_dbm", c.rsl.min_dbm, -110, -60, "dBm", "lower end of the detector range"));
  k.push_back(number("rsl.max_dbm", c.rsl.max_dbm, -30, -10, "dBm", "upper end of the detector range (above the planned RSL)"));
  k.push_back(number("rsl.update_hz", c.rsl.update_hz, 1, 1000, "Hz", "new readings per second"));
  // The ODU's test port and the ADC (aa/hal/rsl_adc.hpp): the firmware is configured with the nominal mapping.
  plant::RslPortParams& port = c.rsl.port;
  k.push_back(number("rsl.adc_full_scale_v", port.adc_full_scale_v, 0.5, 10, "V", "ADC input at its top code"));
  k.push_back(number("rsl.adc_bits", port.adc_bits, 8, 16, "bit", "ADC resolution"));
  k.push_back(signed_number("rsl.adc_slope_mv_per_db", port.slope_mv_per_db, 1, 200, "mV/dB",
                            "test-port slope (negative: inverted); the planned RSL must fall inside the ADC's span"));
  k.push_back(number("rsl.adc_zero_dbm", port.zero_dbm, -300, 300, "dBm", "level at which the test port reads 0 V"));
  k.push_back(number("rsl.attenuator_db", port.attenuator_db, 0, 30, "dB", "ODU attenuator step in front of the detector (0: none)"));
  k.push_back(number("rsl.attenuator_on_dbm", port.attenuator_on_dbm, -99, 0, "dBm", "the attenuator switches in above this level"));
  k.push_back(number("rsl.attenuator_off_dbm", port.attenuator_off_dbm, -100, -1, "dBm", "and out below this one (< on)"));
  k.push_back(number("rsl.slope_error_pct", port.slope_error_pct, -10, 10, "%", "true slope against the nominal (the firmware's), about mid-scale"));

  k.push_back(number("motors.supply_v", c.supply_v, 1, 48, "V", "driver supply (saturation of the drive)"));
  add_motor_keys(k, "motors.h", c.motor_h);
  add_motor_keys(k, "motors.v", c.motor_v);

  k.push_back(number("encoders.h_counts_per_rev", c.encoder_h.counts_per_rev, 4, 1 << 24, "counts/rev", "x4 counts per motor turn, M1"));
  k.push_back(number("encoders.v_counts_per_rev", c.encoder_v.counts_per_rev, 4, 1 << 24, "counts/rev", "x4 counts per motor turn, M3"));

  k.push_back(number("relay.operate_s", c.relay.operate_s, 0, 0.1, "s", "coil on until NO closes"));
  k.push_back(number("relay.release_s", c.relay.release_s, 0, 0.1, "s", "coil off until NC closes"));
  k.push_back(number("relay.bounce_s", c.relay.bounce_s, 0, 0.05, "s", "contact bounce after first make"));
  k.push_back(number("relay.bounce_count", c.relay.bounce_count, 0, 20, "count", "open gaps while bouncing"));

  k.push_back(number("mount.q1_init_deg", c.mount.q1_init_deg, -45, 45, "deg", "horizontal joint angle at start"));
  k.push_back(number("mount.q2_init_deg", c.mount.q2_init_deg, -45, 45, "deg", "vertical joint angle at start"));
  k.push_back(number("mount.limit_switch_deg", c.mount.travel.limit_switch_deg, 2, 90, "deg", "limit switches at +/- this angle"));
  k.push_back(number("mount.hard_stop_deg", c.mount.travel.hard_stop_deg, 3, 95, "deg", "mechanical stops at +/- this angle"));
  k.push_back(number("mount.soft_limit_deg", c.mount.soft_limit_deg, 1, 89, "deg", "firmware soft limits at +/- this angle (inside the limit switches)"));
  return k;
}

// Fields of the array entries: [[event]] by kind, and [[drive]].
template <typename Entry>
struct FieldSpec {
  const char* name;
  double Entry::*member;
  double lo;
  double hi;
  bool required;
  const char* unit;
  const char* meaning;
};

using EventField = FieldSpec<Event>;
const std::map<std::string, std::pair<EventKind, std::vector<EventField>>>& event_schema() {
  static const std::map<std::string, std::pair<EventKind, std::vector<EventField>>> schema = {
      {"slip",
       {EventKind::slip,
        {{"az_deg", &Event::az_deg, -90, 90, false, "deg", "step rotation of the base about the vertical"},
         {"el_deg", &Event::el_deg, -90, 90, false, "deg", "step rotation of the base about the horizontal"}}}},
      {"far_slip",
       {EventKind::far_slip,
        {{"az_deg", &Event::az_deg, -90, 90, false, "deg", "step turn of the far-end dish about its vertical"},
         {"el_deg", &Event::el_deg, -90, 90, false, "deg", "step turn of the far-end dish about its horizontal"}}}},
      {"drift",
       {EventKind::drift,
        {{"az_dps", &Event::az_dps, -10, 10, false, "deg/s", "base rotation rate about the vertical"},
         {"el_dps", &Event::el_dps, -10, 10, false, "deg/s", "base rotation rate about the horizontal"},
         {"duration_s", &Event::duration_s, 0.001, 7 * 86400.0, true, "s", "how long the drift lasts"}}}},
      {"wind",
       {EventKind::wind,
        {{"amplitude_deg", &Event::amplitude_deg, 0, 10, true, "deg", "sway amplitude (sinusoid)"},
         {"frequency_hz", &Event::frequency_hz, 0.01, 20, true, "Hz", "sway frequency"},
         {"direction_deg", &Event::direction_deg, -180, 180, false, "deg", "sway direction: 0 az, 90 el"},
         {"gust_amplitude_deg", &Event::gust_amplitude_deg, 0, 10, false, "deg", "peak deflection of one gust"},
         {"gust_rate_per_min", &Event::gust_rate_per_min, 0, 60, false, "1/min", "mean gust arrivals (Poisson)"},
         {"gust_duration_s", &Event::gust_duration_s, 0.1, 120, false, "s", "length of one gust"},
         {"duration_s", &Event::duration_s, 0.001, 7 * 86400.0, true, "s", "how long the wind blows"}}}},
      {"rain",
       {EventKind::rain,
        {{"rate_mm_h", &Event::rate_mm_h, 0, 300, true, "mm/h", "rain rate at the plateau"},
         {"duration_s", &Event::duration_s, 0.001, 7 * 86400.0, true, "s", "how long it rains, ramps included"},
         {"ramp_s", &Event::ramp_s, 0, 3600, false, "s", "rise and fall time of the rate"}}}},
      {"power_loss",
       {EventKind::power_loss,
        {{"duration_s", &Event::duration_s, 0.001, 86400, true, "s", "supply off: firmware, bridge and relay coil dead"}}}},
      {"fault",
       {EventKind::fault,
        {{"duration_s", &Event::duration_s, 0.001, 86400, true, "s", "how long the fault lasts (hang: until the watchdog resets)"},
         {"work_us", &Event::work_us, 1, 1e6, false, "us", "overrun slow: extra work per cycle-counter read"}}}},
  };
  return schema;
}

struct FaultSpec {
  FaultType type;
  bool has_axis;
  std::vector<FaultMode> modes;  // empty: takes no mode
};

const std::vector<std::pair<std::string, FaultSpec>>& fault_schema() {
  static const std::vector<std::pair<std::string, FaultSpec>> schema = {
      {"stall", {FaultType::stall, true, {}}},
      {"encoder", {FaultType::encoder, true, {FaultMode::frozen, FaultMode::jump, FaultMode::reversed}}},
      {"limit_switch", {FaultType::limit_switch, true, {}}},
      {"relay", {FaultType::relay, false, {FaultMode::welded, FaultMode::open}}},
      {"rsl_sensor", {FaultType::rsl_sensor, false, {FaultMode::stuck, FaultMode::rail, FaultMode::silent}}},
      {"brownout", {FaultType::brownout, false, {}}},
      {"overrun", {FaultType::overrun, false, {FaultMode::slow, FaultMode::hang}}},
  };
  return schema;
}

std::string joined(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : " | ") + w;
  return out;
}

std::string fault_names() {
  std::vector<std::string> names;
  for (const auto& [name, spec] : fault_schema()) names.push_back(name);
  return joined(names);
}

std::string mode_names(const FaultSpec& spec) {
  std::vector<std::string> names;
  for (const FaultMode m : spec.modes) names.emplace_back(fault_mode_name(m));
  return joined(names);
}

using CommandField = FieldSpec<CommandEntry>;
const std::map<std::string, std::pair<CommandKind, std::vector<CommandField>>>& command_schema() {
  constexpr double kAny = 1e6;  // the firmware judges the range and acknowledges
  static const std::map<std::string, std::pair<CommandKind, std::vector<CommandField>>> schema = {
      {"goto",
       {CommandKind::go_to,
        {{"q1_deg", &CommandEntry::q1_deg, -kAny, kAny, true, "deg", "horizontal target (the firmware checks its range)"},
         {"q2_deg", &CommandEntry::q2_deg, -kAny, kAny, true, "deg", "vertical target (the firmware checks its range)"}}}},
      {"jog", {CommandKind::jog, {{"delta_deg", &CommandEntry::delta_deg, -kAny, kAny, true, "deg", "relative move of the axis"}}}},
      {"stop", {CommandKind::stop, {}}},
      {"commission",
       {CommandKind::commission,
        {{"az_deg", &CommandEntry::q1_deg, -kAny, kAny, true, "deg", "the installer's rough bearing, horizontal joint angle (the firmware checks its range)"},
         {"el_deg", &CommandEntry::q2_deg, -kAny, kAny, true, "deg", "the installer's rough bearing, vertical joint angle"},
         {"radius_deg", &CommandEntry::radius_deg, -kAny, kAny, true, "deg", "the search's half-width per axis around it (0 < r <= the configured search radius)"}}}},
      {"clear_fault", {CommandKind::clear_fault, {}}},
      {"get_param", {CommandKind::get_param, {}}},
      {"set_param",
       {CommandKind::set_param,
        {{"value", &CommandEntry::value, -2147483648.0, 2147483647.0, true, "-",
          "the new value, an integer in the parameter's unit (the firmware checks its range)"}}}},
      {"set_gains",
       {CommandKind::set_gains,
        {{"kp_v_per_deg", &CommandEntry::kp_v_per_deg, -kAny, kAny, true, "V/deg", "servo proportional gain"},
         {"ti_s", &CommandEntry::ti_s, -kAny, kAny, false, "s", "integral time (0: none)"},
         {"td_s", &CommandEntry::td_s, -kAny, kAny, false, "s", "derivative time (0: none)"}}}},
  };
  return schema;
}

const std::vector<FieldSpec<DriveEntry>>& drive_schema() {
  static const std::vector<FieldSpec<DriveEntry>> schema = {
      {"volts", &DriveEntry::volts, -48, 48, true, "V", "driver voltage on the selected axis (|volts| <= motors.supply_v)"}};
  return schema;
}

// Reads the numeric fields of one array entry; rejects unknown fields.
template <typename Entry>
void read_fields(const toml::table& entry, const std::string& source, const std::string& prefix,
                 const std::vector<FieldSpec<Entry>>& fields,
                 const std::vector<std::string>& handled, Entry& out) {
  for (auto&& [name, node] : entry) {
    const std::string field(name.str());
    const Where where = where_of(source, node);
    bool known = std::find(handled.begin(), handled.end(), field) != handled.end();
    for (const auto& spec : fields) {
      if (field == spec.name) {
        out.*(spec.member) = read_number(node, where, prefix + "." + field, spec.lo, spec.hi, spec.unit);
        known = true;
      }
    }
    if (!known) fail(where, prefix + "." + field, "unknown key");
  }
  for (const auto& spec : fields) {
    if (spec.required && !entry.contains(spec.name)) {
      fail(where_of(source, entry), prefix + "." + spec.name, "missing (required)");
    }
  }
}

const toml::table& as_entry_table(const toml::node& node, const std::string& source,
                                  const std::string& key) {
  const auto* table = node.as_table();
  if (table == nullptr) fail(where_of(source, node), key, "expected a table ([[" + key + "]])");
  return *table;
}

double read_time(const toml::table& entry, const std::string& source, const std::string& prefix) {
  const auto* node = entry.get("t_s");
  if (node == nullptr) fail(where_of(source, entry), prefix + ".t_s", "missing (required)");
  return read_number(*node, where_of(source, *node), prefix + ".t_s", 0, 7 * 86400.0, "s");
}

std::string read_word(const toml::table& entry, const std::string& source, const std::string& prefix,
                      const char* field) {
  const auto* node = entry.get(field);
  const std::string key = prefix + "." + field;
  if (node == nullptr) fail(where_of(source, entry), key, "missing (required)");
  const auto* s = node->as_string();
  if (s == nullptr) fail(where_of(source, *node), key, "expected a string, got " + type_name(*node));
  return s->get();
}

// The words of a fault event: fault, axis, mode; numbers go through the schema.
void read_fault_words(const toml::table& entry, const std::string& source, Event& event) {
  const std::string name = read_word(entry, source, "event.fault", "fault");
  const auto found = std::find_if(fault_schema().begin(), fault_schema().end(), [&](const auto& f) { return f.first == name; });
  if (found == fault_schema().end()) {
    fail(where_of(source, *entry.get("fault")), "event.fault.fault", "'" + echo(name) + "' is not one of " + fault_names());
  }
  const FaultSpec& spec = found->second;
  event.fault = spec.type;
  if (const auto* axis = entry.get("axis")) {
    const std::string key = "event.fault.axis";
    if (!spec.has_axis) fail(where_of(source, *axis), key, "fault '" + name + "' takes no axis");
    const std::string word = read_word(entry, source, "event.fault", "axis");
    if (word != "az" && word != "el" && word != "q1" && word != "q2") {
      fail(where_of(source, *axis), key, "'" + echo(word) + "' is not one of az | el | q1 | q2");
    }
    event.axis = word == "el" || word == "q2" ? 1 : 0;
  }
  const auto* mode = entry.get("mode");
  if (spec.modes.empty()) {
    if (mode != nullptr) fail(where_of(source, *mode), "event.fault.mode", "fault '" + name + "' takes no mode");
    return;
  }
  if (mode == nullptr) fail(where_of(source, entry), "event.fault.mode", "missing (required for '" + name + "': " + mode_names(spec) + ")");
  const std::string word = read_word(entry, source, "event.fault", "mode");
  for (const FaultMode m : spec.modes) {
    if (word == fault_mode_name(m)) {
      event.mode = m;
      return;
    }
  }
  fail(where_of(source, *mode), "event.fault.mode", "'" + echo(word) + "' is not one of " + mode_names(spec) + " (fault '" + name + "')");
}


void read_events(const toml::array& array, const std::string& source, ScenarioConfig& config) {
  for (const auto& node : array) {
    const auto& entry = as_entry_table(node, source, "event");
    const std::string kind = read_word(entry, source, "event", "kind");
    const auto found = event_schema().find(kind);
    if (found == event_schema().end()) {
      fail(where_of(source, *entry.get("kind")), "event.kind",
           "'" + echo(kind) + "' is not one of slip | far_slip | drift | wind | rain | power_loss | fault");
    }
    Event event;
    event.kind = found->second.first;
    event.t_s = read_time(entry, source, "event");
    event.line = static_cast<int>(entry.source().begin.line);
    std::vector<std::string> handled = {"kind", "t_s"};
    if (event.kind == EventKind::fault) {
      read_fault_words(entry, source, event);
      handled.insert(handled.end(), {"fault", "axis", "mode"});
    }
    read_fields(entry, source, "event." + kind, found->second.second, handled, event);
    config.events.push_back(event);
  }
}

void read_drives(const toml::array& array, const std::string& source, ScenarioConfig& config) {
  for (const auto& node : array) {
    const auto& entry = as_entry_table(node, source, "drive");
    DriveEntry drive;
    drive.t_s = read_time(entry, source, "drive");
    const std::string axis = read_word(entry, source, "drive", "axis");
    if (axis != "az" && axis != "el") {
      fail(where_of(source, *entry.get("axis")), "drive.axis", "'" + echo(axis) + "' is not one of az | el");
    }
    drive.axis = axis == "az" ? DriveAxis::az : DriveAxis::el;
    drive.line = static_cast<int>(entry.source().begin.line);
    read_fields(entry, source, "drive", drive_schema(), {"t_s", "axis"}, drive);
    config.drives.push_back(drive);
  }
}

// A firmware parameter's key ("servo[0].kp_mv_per_deg": docs/parameters.md) as its id.
int read_param_key(const toml::table& entry, const std::string& source, const std::string& context) {
  const std::string key = read_word(entry, source, context, "key");
  const std::size_t dot = key.find('.');
  fw::ParamId id{};
  if (dot == std::string::npos || !fw::find_param(key.substr(0, dot).c_str(), key.substr(dot + 1).c_str(), id)) {
    fail(where_of(source, *entry.get("key")), context + ".key", "'" + echo(key) + "' is not a firmware parameter (docs/parameters.md)");
  }
  return static_cast<int>(id);
}

void read_commands(const toml::array& array, const std::string& source, ScenarioConfig& config) {
  for (const auto& node : array) {
    const auto& entry = as_entry_table(node, source, "command");
    const std::string kind = read_word(entry, source, "command", "kind");
    const auto found = command_schema().find(kind);
    if (found == command_schema().end()) {
      fail(where_of(source, *entry.get("kind")), "command.kind", "'" + echo(kind) + "' is not one of goto | jog | stop | set_gains | clear_fault | get_param | set_param | commission");
    }
    CommandEntry command;
    command.kind = found->second.first;
    command.t_s = read_time(entry, source, "command");
    command.line = static_cast<int>(entry.source().begin.line);
    std::vector<std::string> handled = {"kind", "t_s"};
    if (command.kind == CommandKind::jog || command.kind == CommandKind::set_gains) {
      const std::string axis = read_word(entry, source, "command." + kind, "axis");
      if (axis != "az" && axis != "el" && axis != "q1" && axis != "q2") {
        fail(where_of(source, *entry.get("axis")), "command." + kind + ".axis", "'" + echo(axis) + "' is not one of az | el | q1 | q2");
      }
      command.axis = axis == "el" || axis == "q2" ? 1 : 0;
      handled.push_back("axis");
    }
    if (command.kind == CommandKind::get_param || command.kind == CommandKind::set_param) {
      command.param_id = read_param_key(entry, source, "command." + kind);
      handled.push_back("key");
    }
    read_fields(entry, source, "command." + kind, found->second.second, handled, command);
    if (command.kind == CommandKind::set_param && command.value != std::round(command.value)) {
      fail(where_of(source, *entry.get("value")), "command.set_param.value", "must be an integer (in the parameter's unit)");
    }
    config.commands.push_back(command);
  }
}

void read_tables(const toml::table& table, const std::string& prefix, const std::string& source,
                 std::map<std::string, KeyBinding>& keys, ScenarioConfig& config) {
  for (auto&& [name, node] : table) {
    const std::string key = prefix.empty() ? std::string(name.str()) : prefix + "." + std::string(name.str());
    if (prefix.empty() && (key == "event" || key == "drive" || key == "command")) {
      const auto* array = node.as_array();
      if (array == nullptr) fail(where_of(source, node), key, "expected an array of tables ([[" + key + "]])");
      if (key == "event") read_events(*array, source, config);
      else if (key == "drive") read_drives(*array, source, config);
      else read_commands(*array, source, config);
      continue;
    }
    const auto is_prefix = [&](const auto& entry) { return entry.first.rfind(key + ".", 0) == 0; };
    const bool names_table = std::any_of(keys.begin(), keys.end(), is_prefix);
    if (const auto* sub = node.as_table()) {
      if (!names_table) fail(where_of(source, node), key, "unknown table");
      read_tables(*sub, key, source, keys, config);
      continue;
    }
    // `sim = [1, 2]`: a known table given as something else.
    if (names_table) fail(where_of(source, node), key, "expected a table ([" + key + "]), got " + type_name(node));
    const auto found = keys.find(key);
    if (found == keys.end()) fail(where_of(source, node), key, "unknown key (aa-sim --list-keys lists them)");
    const Where where = where_of(source, node);
    found->second.assign(node, where);
    config.assigned.push_back({key, where.origin, node.source().begin.line});
  }
}

std::map<std::string, KeyBinding> key_map(ScenarioConfig& config) {
  std::map<std::string, KeyBinding> map;
  for (auto& binding : bindings(config)) map.emplace(binding.key, std::move(binding));
  return map;
}

}  // namespace

ScenarioConfig parse_scenario(const std::string& toml_text, const std::string& source_name) {
  toml::table table;
  try {
    table = toml::parse(toml_text, source_name);
  } catch (const toml::parse_error& error) {
    throw ScenarioError(printable(source_name + ":" + std::to_string(error.source().begin.line) +
                                  ": TOML syntax: " + std::string(error.description())));
  }
  ScenarioConfig config;
  config.source = source_name;
  auto keys = key_map(config);
  read_tables(table, "", source_name, keys, config);
  return config;
}

ScenarioConfig load_scenario_file(const std::string& path) {
  // A scenario is a few kB (10^5 events are a few MB); the cap keeps /dev/zero from filling memory.
  constexpr std::size_t kMaxBytes = std::size_t{128} << 20;
  const std::string source = printable(path);
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file) throw ScenarioError(source + ": cannot open the scenario file: " + std::strerror(errno));
  std::string text;
  char buffer[1 << 16];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, file.get())) > 0) {
    text.append(buffer, n);
    if (text.size() > kMaxBytes) throw ScenarioError(source + ": the scenario file is larger than 128 MiB");
  }
  // Without this a read error (EIO from /proc/self/mem) would look like an empty file: the defaults.
  if (std::ferror(file.get()) != 0) throw ScenarioError(source + ": cannot read the scenario file: " + std::strerror(errno));
  return parse_scenario(text, source);
}

void apply_value(ScenarioConfig& config, const std::string& key, const std::string& text, const std::string& origin) {
  const Where where{origin};
  auto keys = key_map(config);
  const auto found = keys.find(key);
  if (found == keys.end()) fail(where, key, "unknown key (aa-sim --list-keys lists them)");
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + text);
  } catch (const toml::parse_error& error) {
    // A bare word is taken as a string (link.polarization=V); other text TOML cannot read is no value.
    if (text.empty() || std::isalpha(static_cast<unsigned char>(text[0])) == 0) {
      fail(where, key, "'" + echo(text) + "' is not a value: " + std::string(error.description()));
    }
    parsed = toml::table{{"v", text}};
  }
  found->second.assign(*parsed.get("v"), where);
  constexpr int64_t kAfterEveryLine = int64_t{1} << 40;
  config.assigned.push_back({key, origin, kAfterEveryLine + static_cast<int64_t>(config.assigned.size())});
}

void apply_override(ScenarioConfig& config, const std::string& assignment) {
  const std::string origin = "--set " + echo(assignment, kKeyEcho);
  const auto eq = assignment.find('=');
  if (eq == std::string::npos) fail({origin}, assignment, "expected key=value");
  apply_value(config, assignment.substr(0, eq), assignment.substr(eq + 1), origin);
}

namespace {

// The assignment of key that counts (the last), or nullptr when it kept its default.
const KeyOrigin* assignment_of(const ScenarioConfig& config, const std::string& key) {
  const auto found = std::find_if(config.assigned.rbegin(), config.assigned.rend(),
                                  [&](const KeyOrigin& o) { return o.key == key; });
  return found == config.assigned.rend() ? nullptr : &*found;
}

std::string origin_of(const ScenarioConfig& config, const std::string& key) {
  const KeyOrigin* o = assignment_of(config, key);
  return o == nullptr ? config.source : o->where;
}

std::string set_where(const ScenarioConfig& config, const std::string& key) {
  const KeyOrigin* o = assignment_of(config, key);
  return o == nullptr ? "by default" : "from " + o->where;
}

int64_t order_of(const ScenarioConfig& config, const std::string& key) {
  const KeyOrigin* o = assignment_of(config, key);
  return o == nullptr ? -1 : o->order;
}

// Two keys that disagree: the message starts where the one set last came from
// (that assignment broke the pair), and says where the other one was set.
[[noreturn]] void fail_pair(const ScenarioConfig& config, const std::string& key_a, const std::string& key_b,
                            const std::string& why) {
  const bool b_later = order_of(config, key_b) > order_of(config, key_a);
  const std::string& blamed = b_later ? key_b : key_a;
  const std::string& other = b_later ? key_a : key_b;
  fail({origin_of(config, blamed)}, blamed, why + " (" + other + " " + set_where(config, other) + ")");
}

}  // namespace

std::string where_set_last(const ScenarioConfig& config, const std::vector<std::string>& keys) {
  const std::string* last = &config.source;
  int64_t last_order = -1;
  for (const auto& key : keys) {
    if (const KeyOrigin* o = assignment_of(config, key); o != nullptr && o->order > last_order) {
      last = &o->where;
      last_order = o->order;
    }
  }
  return *last;
}

void validate(const ScenarioConfig& config) {
  const auto at_line = [&](int line) { return Where{config.source + ":" + std::to_string(line)}; };
  const auto value = [&](const std::string& key, double v, const char* unit) {
    return key + " = " + format_number(v) + (*unit != 0 ? " " : "") + unit;
  };
  const double ticks = 0.001 / config.sim.step_s;
  if (std::abs(ticks - std::round(ticks)) > 1e-6) {
    fail({origin_of(config, "sim.step_s")}, "sim.step_s",
         format_number(config.sim.step_s) + " does not divide the 1 ms firmware tick");
  }
  const auto within_run = [&](double t_s, int line, const char* key) {
    if (t_s > config.sim.duration_s) {
      fail(at_line(line), key,
           format_number(t_s) + " s is after the end of the run (" + value("sim.duration_s", config.sim.duration_s, "s") +
               " " + set_where(config, "sim.duration_s") + ")");
    }
  };
  for (const auto& event : config.events) within_run(event.t_s, event.line, "event.t_s");
  for (const auto& command : config.commands) within_run(command.t_s, command.line, "command.t_s");
  for (const auto& drive : config.drives) {
    within_run(drive.t_s, drive.line, "drive.t_s");
    if (std::abs(drive.volts) > config.supply_v) {
      fail(at_line(drive.line), "drive.volts",
           format_number(drive.volts) + " V exceeds the supply " + value("motors.supply_v", config.supply_v, "V") + " " +
               set_where(config, "motors.supply_v"));
    }
  }
  if (!config.commands.empty() && !config.drives.empty()) {
    fail(at_line(config.drives.front().line), "drive",
         "[[drive]] (open loop, no firmware) and [[command]] (to the firmware, line " +
             std::to_string(config.commands.front().line) + ") exclude each other");
  }
  const auto& travel = config.mount.travel;
  if (travel.hard_stop_deg <= travel.limit_switch_deg) {
    fail_pair(config, "mount.hard_stop_deg", "mount.limit_switch_deg",
              value("mount.hard_stop_deg", travel.hard_stop_deg, "deg") + " must be beyond " +
                  value("mount.limit_switch_deg", travel.limit_switch_deg, "deg"));
  }
  if (config.mount.soft_limit_deg >= travel.limit_switch_deg) {
    fail_pair(config, "mount.soft_limit_deg", "mount.limit_switch_deg",
              value("mount.soft_limit_deg", config.mount.soft_limit_deg, "deg") + " must be inside " +
                  value("mount.limit_switch_deg", travel.limit_switch_deg, "deg"));
  }
  // The plant would clamp a start beyond the stops to the stop, silently.
  for (const auto& [key, q_deg] : {std::pair<std::string, double>{"mount.q1_init_deg", config.mount.q1_init_deg},
                                   {"mount.q2_init_deg", config.mount.q2_init_deg}}) {
    if (std::abs(q_deg) >= travel.hard_stop_deg) {
      fail_pair(config, key, "mount.hard_stop_deg",
                value(key, q_deg, "deg") + " must be inside the hard stops at +/- " +
                    value("mount.hard_stop_deg", travel.hard_stop_deg, "deg"));
    }
  }
  if (config.rsl.min_dbm >= config.rsl.max_dbm) {
    fail_pair(config, "rsl.min_dbm", "rsl.max_dbm",
              value("rsl.min_dbm", config.rsl.min_dbm, "dBm") + " must be below " +
                  value("rsl.max_dbm", config.rsl.max_dbm, "dBm"));
  }
  const plant::RslPortParams& port = config.rsl.port;
  if (port.attenuator_db > 0 && port.attenuator_off_dbm >= port.attenuator_on_dbm) {
    fail_pair(config, "rsl.attenuator_off_dbm", "rsl.attenuator_on_dbm",
              value("rsl.attenuator_off_dbm", port.attenuator_off_dbm, "dBm") + " must be below " +
                  value("rsl.attenuator_on_dbm", port.attenuator_on_dbm, "dBm") + " (hysteresis)");
  }
  try {
    plant::AntennaPattern far(config.link.remote_antenna, config.link.frequency_ghz * 1e9);
  } catch (const std::invalid_argument&) {
    fail_pair(config, "link.far_diameter_m", "link.frequency_ghz",
              value("link.far_diameter_m", config.link.remote_antenna.diameter_m, "m") + " is too small a dish for " +
                  value("link.frequency_ghz", config.link.frequency_ghz, "GHz") + " (no main lobe in front of it)");
  }
}

const char* fault_type_name(FaultType type) {
  for (const auto& [name, spec] : fault_schema()) {
    if (spec.type == type) return name.c_str();
  }
  return "?";
}

const char* fault_mode_name(FaultMode mode) {
  switch (mode) {
    case FaultMode::none: return "none";
    case FaultMode::frozen: return "frozen";
    case FaultMode::jump: return "jump";
    case FaultMode::reversed: return "reversed";
    case FaultMode::welded: return "welded";
    case FaultMode::open: return "open";
    case FaultMode::stuck: return "stuck";
    case FaultMode::rail: return "rail";
    case FaultMode::silent: return "silent";
    case FaultMode::slow: return "slow";
    case FaultMode::hang: return "hang";
  }
  return "?";
}

std::vector<KeyDoc> list_keys() {
  ScenarioConfig defaults;
  std::vector<KeyDoc> docs;
  for (const auto& b : bindings(defaults)) docs.push_back({b.key, b.text(), b.unit, b.meaning});
  for (const auto& [kind, entry] : event_schema()) {
    docs.push_back({"event." + kind + ".t_s", "-", "s", "start time (required)"});
    for (const auto& f : entry.second) {
      docs.push_back({"event." + kind + "." + f.name, f.required ? "required" : format_number(Event{}.*(f.member)), f.unit,
                      std::string(f.meaning) + " (" + format_number(f.lo) + " .. " + format_number(f.hi) + ")"});
    }
  }
  docs.push_back({"event.fault.fault", "required", "-", fault_names()});
  docs.push_back({"event.fault.axis", "az", "-", "stall, encoder, limit_switch: az | el (or q1 | q2)"});
  std::string modes;
  for (const auto& [name, spec] : fault_schema()) {
    if (!spec.modes.empty()) modes += (modes.empty() ? "" : "; ") + name + ": " + mode_names(spec);
  }
  docs.push_back({"event.fault.mode", "-", "-", "required for " + modes});
  for (const auto& [kind, entry] : command_schema()) {
    docs.push_back({"command." + kind + ".t_s", "-", "s", "when the operator sends it (required)"});
    if (entry.first == CommandKind::jog || entry.first == CommandKind::set_gains) {
      docs.push_back({"command." + kind + ".axis", "required", "-", "az | el (or q1 | q2)"});
    }
    if (entry.first == CommandKind::get_param || entry.first == CommandKind::set_param) {
      docs.push_back({"command." + kind + ".key", "required", "-", "a firmware parameter's key, e.g. servo[0].kp_mv_per_deg (docs/parameters.md)"});
    }
    for (const auto& f : entry.second) {
      docs.push_back({"command." + kind + "." + f.name, f.required ? "required" : format_number(CommandEntry{}.*(f.member)), f.unit, f.meaning});
    }
  }
  docs.push_back({"drive.t_s", "-", "s", "open loop: from this time on (required)"});
  docs.push_back({"drive.axis", "-", "-", "open loop: az | el, selects the relay position (required)"});
  for (const auto& f : drive_schema()) docs.push_back({std::string("drive.") + f.name, "required", f.unit, f.meaning});
  return docs;
}

}  // namespace aa::sim
