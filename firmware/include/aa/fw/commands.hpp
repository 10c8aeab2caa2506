#pragma once
// Operator commands as they arrive on the command port: LCM-encoded
// aamsg.command_t bytes, decoded and validated here, by the firmware itself,
// so the same code guards a serial link on a real board. Anything that does
// not decode or is out of range is rejected with a reason and changes nothing.
#include <cstddef>
#include <cstdint>

#include "aa/fw/fixed_point.hpp"
#include "aa/fw/reasons.hpp"
#include "aa/hal/status.hpp"

namespace aa::fw {

enum class CommandKind : int8_t {
  stop = 0, go_to = 1, jog = 2, set_gains = 3,
  start_align = 4, abort = 5, hold = 6, set_expected_rsl = 7, set_thresholds = 8, clear_fault = 9,
  get_param = 10, set_param = 11, commission = 12,
};

struct GainsCommand {
  int32_t kp_mv_per_deg;  // proportional gain
  int32_t ti_ms;          // integral time, 0 = none
  int32_t td_ms;          // derivative time, 0 = none
};

struct Command {
  int32_t seq = 0;
  CommandKind kind = CommandKind::stop;
  hal::Axis axis = hal::Axis::q1;
  Q16_16 target_deg[hal::kAxisCount] = {};  // go_to
  Q16_16 delta_deg{};                       // jog
  GainsCommand gains{};                     // set_gains
  int32_t expected_rsl_cdbm = 0;            // set_expected_rsl
  int32_t alarm_margin_cdb = 0;             // set_thresholds
  int32_t hysteresis_cdb = 0;               // set_thresholds
  int32_t hold_ms = 0;                      // set_thresholds
  int16_t param_id = -1;                    // get_param, set_param: a known ParamId (else -1)
  int32_t param_value = 0;                  // set_param: within the parameter's range
  int32_t bearing_mdeg[hal::kAxisCount] = {};  // commission: the installer's rough bearing (q1, q2)
  int32_t radius_mdeg = 0;                  // commission: the search's half-width per axis, > 0
};

// The gains', thresholds' and expected RSL's ranges are the parameter
// table's (params.hpp).
struct CommandLimits {
  int32_t soft_limit_mdeg;       // |target| of a goto or the result of a jog
};

struct DecodedCommand {
  bool accepted = false;
  int32_t seq = -1;             // -1 when the frame did not decode
  int8_t kind = -1;             // -1 when the frame did not decode
  AckReason reason = AckReason::none;  // why not accepted
  Command command{};
};

// Decodes one frame and checks what can be checked without the mount's
// state: the type fingerprint, kind, axis, parameter id and value ranges. A jog's range is
// checked by the caller against its current target (jog_target_ok).
DecodedCommand decode_command(const uint8_t* frame, std::size_t len, const CommandLimits& limits);

// Whether current + delta stays inside the soft limit (no overflow for any input).
bool jog_target_ok(Q16_16 current_deg, Q16_16 delta_deg, const CommandLimits& limits);

}  // namespace aa::fw
