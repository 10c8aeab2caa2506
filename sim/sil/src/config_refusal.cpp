#include "aa/sil/config_refusal.hpp"

#include <cstdio>
#include <string_view>

#include "aa/ground/reason_text.hpp"

namespace aa::sil {
namespace {

// Where firmware_config_for takes a firmware field from, and how to show it.
struct FieldSource {
  std::string_view field;  // "part.field" as the firmware names it
  const char* keys;        // the scenario key(s) it is derived from
  const char* name;        // what it is, in the message
  double per_unit;         // firmware units per shown unit (mdeg per deg: 1000)
  const char* unit;        // the shown unit
};

// The planned RSL against the levels the ADC's span covers.
constexpr const char* kPlannedRsl =
    "link.distance_km, link.tx_power_dbm, link.frequency_ghz, antenna.diameter_m, link.far_diameter_m, "
    "rsl.adc_slope_mv_per_db, rsl.adc_zero_dbm, rsl.adc_full_scale_v";
// The reading's range against the planned RSL (the expected level).
constexpr const char* kRangeMin =
    "rsl.min_dbm, link.distance_km, link.tx_power_dbm, link.frequency_ghz, antenna.diameter_m, link.far_diameter_m";
constexpr const char* kRangeMax =
    "rsl.max_dbm, link.distance_km, link.tx_power_dbm, link.frequency_ghz, antenna.diameter_m, link.far_diameter_m";
constexpr const char* kBeam = "antenna.diameter_m, link.frequency_ghz, antenna.taper_p";

constexpr FieldSource kSources[] = {
    {"align.beamwidth_mdeg", kBeam, "beamwidth", 1000, "deg"},
    {"align.peak_sweep_mdeg", kBeam, "peak sweep (0.6 beamwidth)", 1000, "deg"},
    {"align.search_step_mdeg", kBeam, "search step (half the beamwidth)", 1000, "deg"},
    {"align.rsl_lag_ms", "rsl.agc_tau_s, rsl.update_hz", "RSL lag (AGC tau + half an update period)", 1000, "s"},
    {"align.soft_limit_mdeg", "mount.soft_limit_deg", "soft limit", 1000, "deg"},
    {"align.rsl_update_hz", "rsl.update_hz", "reading rate", 1, "Hz"},
    {"align.agc_tau_ms", "rsl.agc_tau_s", "AGC time constant", 1000, "s"},
    {"align.noise_cdb", "rsl.noise_db_rms", "reading noise", 100, "dB"},
    {"align.resolution_cdb", "rsl.resolution_db", "reading resolution", 100, "dB"},
    {"rsl.expected_rsl_cdbm", kPlannedRsl, "planned RSL", 100, "dBm"},
    {"rsl.stale_ms", "rsl.update_hz", "stale-reading time", 1000, "s"},
    {"rsl.adc.full_scale_uv", "rsl.adc_full_scale_v", "ADC full scale", 1e6, "V"},
    {"rsl.adc.bits", "rsl.adc_bits", "ADC resolution", 1, "bit"},
    {"rsl.adc.slope_uv_per_db", "rsl.adc_slope_mv_per_db", "test-port slope", 1000, "mV/dB"},
    {"rsl.adc.zero_cdbm", "rsl.adc_zero_dbm", "test port's 0 V level", 100, "dBm"},
    {"rsl.adc.attenuator_cdb", "rsl.attenuator_db", "attenuator step", 100, "dB"},
    {"rsl.adc.attenuator_on_cdbm", "rsl.attenuator_on_dbm", "attenuator switch-in level", 100, "dBm"},
    {"rsl.adc.attenuator_off_cdbm", "rsl.attenuator_off_dbm, rsl.attenuator_on_dbm", "attenuator switch-out level", 100, "dBm"},
    {"rsl.floor_cdbm", kRangeMin, "bottom of the RSL reading's range", 100, "dBm"},
    {"rsl.ceiling_cdbm", kRangeMax, "top of the RSL reading's range", 100, "dBm"},
    {"faults.rsl_stuck_ms", "rsl.update_hz", "stuck-reading time", 1000, "s"},
    {"faults.rsl_invalid_ms", "rsl.update_hz", "invalid-reading time", 1000, "s"},
    {"relay.operate_ms", "relay.operate_s", "relay operate time", 1000, "s"},
    {"relay.release_ms", "relay.release_s", "relay release time", 1000, "s"},
    {"relay.bounce_ms", "relay.bounce_s", "relay bounce time", 1000, "s"},
    {"firmware.supply_v", "motors.supply_v", "supply", 1, "V"},
    // Either axis: {axis} is h or v.
    {"servo[*].encoder.counts_per_motor_rev", "encoders.{axis}_counts_per_rev", "encoder counts per motor turn", 1, "counts"},
    {"servo[*].encoder.gear_motor_teeth", "motors.{axis}.gear_motor_teeth", "motor gear", 1, "teeth"},
    {"servo[*].encoder.gear_load_teeth", "motors.{axis}.gear_load_teeth", "load gear", 1, "teeth"},
    {"servo[*].soft_limit_deg", "mount.soft_limit_deg", "soft limit", 1, "deg"},
    {"servo[*].trajectory", "motors.{axis}.* (the identified model)", "axis model", 1, ""},
    {"servo[*].pid", "motors.{axis}.* (the identified model)", "servo gains", 1, ""},
};

std::string shown(int64_t value, double per_unit, const char* unit) {
  char text[48];
  std::snprintf(text, sizeof text, "%.6g", static_cast<double>(value) / per_unit);
  return std::string(text) + (*unit != '\0' ? std::string(" ") + unit : "");
}

}  // namespace

std::string scenario_refusal(const fw::ConfigError& error) {
  const std::string part = fw::reason_text(error.part);
  const std::string field = fw::config_key(error);
  // servo[0] is the horizontal axis (keys .h), servo[1] the vertical one (.v).
  const bool servo = error.part == fw::ConfigPart::servo0 || error.part == fw::ConfigPart::servo1;
  const std::string lookup = servo ? std::string("servo[*].") + fw::reason_text(error.field) : field;
  FieldSource source{field, "the firmware configuration derived from the scenario", nullptr, 1, ""};
  for (const FieldSource& s : kSources) {
    if (s.field == lookup) source = s;
  }
  std::string keys = source.keys;
  if (const auto at = keys.find("{axis}"); at != std::string::npos) keys.replace(at, 6, part == "servo[0]" ? "h" : "v");
  std::string text = keys + ": " + (source.name != nullptr ? source.name : field.c_str());
  if (error.numeric) text += " " + shown(error.value, source.per_unit, source.unit);
  text += std::string(" ") + fw::reason_text(error.reason);
  if (error.numeric) text += " " + shown(error.limit, source.per_unit, source.unit);
  return text;
}

}  // namespace aa::sil
