#pragma once
// The firmware's parameters: every value an operator reads and sets by
// command (GET_PARAM and SET_PARAM by id; SET_GAINS, SET_THRESHOLDS and
// SET_EXPECTED_RSL set groups of them), listed once, in AA_FW_PARAMS below,
// in the manner of ArduPilot's var_info and PX4's *_params.yaml.
//
// Per parameter: its id (the enum, in list order: the id on the wire), the
// part and field of FirmwareConfig it is (ConfigPart and ConfigField of
// reasons.hpp: the key is "part.field", the same codes a ConfigError gives,
// their names on the host, aa/ground/reason_text.hpp), its unit, its range (int32, inclusive)
// and its meaning. The default is the value in the configuration the
// firmware is given (default_firmware_config() for the paper's positioner);
// a value an operator set is kept in NV storage (param_store.hpp) and is in
// force again after a restart. docs/parameters.md is generated from this
// list (aa-params-doc; ctest params.doc_current checks it).
//
// The image keeps part and field (as codes) and range only: the key's text,
// the unit and the meaning are for the host's tools and the documentation.
#include <cstddef>
#include <cstdint>

#include "aa/fw/commands.hpp"
#include "aa/fw/fixed_point.hpp"
#include "aa/fw/pid.hpp"
#include "aa/fw/rsl_monitor.hpp"

// X(id, part, field, unit, min, max, meaning)
#define AA_FW_PARAMS(X)                                                                                             \
  X(q1_kp, servo0, kp_mv_per_deg, "mV/deg", 1, 32768000,                                                            \
    "q1 (horizontal) servo: proportional gain K (up to the Q16.16 gain's 32768 V/deg)")                             \
  X(q1_ti, servo0, ti_ms, "ms", 0, 60000, "q1 servo: integral time Ti; 0: no integral action")                      \
  X(q1_td, servo0, td_ms, "ms", 0, 10000, "q1 servo: derivative time Td (filtered at Td / 20); 0: none")            \
  X(q2_kp, servo1, kp_mv_per_deg, "mV/deg", 1, 32768000,                                                            \
    "q2 (vertical) servo: proportional gain K (up to the Q16.16 gain's 32768 V/deg)")                               \
  X(q2_ti, servo1, ti_ms, "ms", 0, 60000, "q2 servo: integral time Ti; 0: no integral action")                      \
  X(q2_td, servo1, td_ms, "ms", 0, 10000, "q2 servo: derivative time Td (filtered at Td / 20); 0: none")            \
  X(expected_rsl, rsl, expected_rsl_cdbm, "cdBm", -20000, 5000,                                                     \
    "the RSL calculated for the path, the alarm's reference; its threshold and clear level must lie inside the "    \
    "RSL ADC's range (the supervisor raises it to a level it measures)")                                            \
  X(alarm_margin, rsl, alarm_margin_cdb, "cdB", 1, 10000, "alarm when the filtered RSL is below expected - margin") \
  X(hysteresis, rsl, hysteresis_cdb, "cdB", 0, 10000,                                                               \
    "the alarm clears above expected - margin + hysteresis; at most the alarm margin")                              \
  X(hold, rsl, hold_ms, "ms", 0, 600000, "a drop must last this long to raise the alarm")

namespace aa::fw {

enum class ParamId : uint8_t {
#define AA_FW_PARAM_ID(id, part, field, unit, min, max, meaning) id,
  AA_FW_PARAMS(AA_FW_PARAM_ID)
#undef AA_FW_PARAM_ID
};

struct ParamInfo {
  ConfigPart part;    // FirmwareConfig member (servo[0], rsl)
  ConfigField field;  // its field in the parameter's unit (kp_mv_per_deg); texts: aa/ground/reason_text.hpp
  int32_t min;
  int32_t max;
};

inline constexpr ParamInfo kParams[] = {
#define AA_FW_PARAM_INFO(id, part, field, unit, min, max, meaning) {ConfigPart::part, ConfigField::field, min, max},
    AA_FW_PARAMS(AA_FW_PARAM_INFO)
#undef AA_FW_PARAM_INFO
};
inline constexpr std::size_t kParamCount = sizeof kParams / sizeof kParams[0];
static_assert(kParamCount <= 32, "a set of parameters is a 32-bit mask");

constexpr std::size_t index(ParamId id) { return static_cast<std::size_t>(id); }
constexpr uint32_t param_bit(ParamId id) { return uint32_t{1} << index(id); }
constexpr const ParamInfo& param_info(ParamId id) { return kParams[index(id)]; }
static_assert(param_info(ParamId::q1_kp).max == to_milli(Q16_16::max()), "kp: what a Q16.16 gain holds, in mV/deg");
static_assert(param_info(ParamId::expected_rsl).min == kRslLevelMinCdbm && param_info(ParamId::expected_rsl).max == kRslLevelMaxCdbm,
              "the expected RSL's range is the levels the firmware converts");

// The parameters of one axis servo's gains (kp, ti, td), and of the RSL
// alarm's thresholds: each group is set as one.
constexpr ParamId kGainParams[2][3] = {{ParamId::q1_kp, ParamId::q1_ti, ParamId::q1_td},
                                       {ParamId::q2_kp, ParamId::q2_ti, ParamId::q2_td}};
constexpr ParamId kThresholdParams[3] = {ParamId::alarm_margin, ParamId::hysteresis, ParamId::hold};

// Why value is not a value of the parameter (nullptr: within its range).
constexpr AckReason param_range_refusal(ParamId id, int32_t value) {
  if (value < param_info(id).min) return AckReason::param_below_min;
  if (value > param_info(id).max) return AckReason::param_above_max;
  return AckReason::none;
}

// The values of every parameter, as the parts have them: the two servos'
// PID settings and the RSL monitor's configuration.
struct ParamSources {
  const PidConfig& pid_q1;
  const PidConfig& pid_q2;
  const RslMonitor::Config& rsl;
};
int32_t param_value(const ParamSources& from, ParamId id);

// A servo's PID settings with gains K, Ti and Td (the derivative filter at
// Td / 20), the rest as in pid.
PidConfig with_gains(PidConfig pid, const GainsCommand& gains);

}  // namespace aa::fw
