#pragma once
// Everything the firmware is configured with at start-up, and the defaults
// for the paper's positioner (identified model of each axis, encoder scale,
// gains, limits, relay timing).
#include "aa/fw/alignment.hpp"
#include "aa/fw/axis_servo.hpp"
#include "aa/fw/commands.hpp"
#include "aa/fw/fault_monitor.hpp"
#include "aa/fw/fixed_point.hpp"
#include "aa/fw/relay_switch.hpp"
#include "aa/fw/rsl_monitor.hpp"

namespace aa::fw {

inline constexpr uint32_t kTickHz = 1000;  // the base tick: servo rate

struct FirmwareConfig {
  ServoConfig servo[hal::kAxisCount];  // [q1 horizontal, q2 vertical]
  RelaySwitch::Config relay;
  Q16_16 supply_v{};                   // the bridge's supply: duty = |volts| / supply
  CommandLimits commands{};
  RslMonitor::Config rsl{};
  AlignmentSupervisor::Config align{};
  FaultMonitor::Config faults{};
  uint32_t nv_position_offset = 0;  // where the last good position lives in NV storage (fixed width: the PIL link sends the config as bytes)
  uint32_t nv_params_offset = 64;   // where the parameter store lives (2 x ParamStore::kSlotBytes), apart from the position's 32 bytes
};

// Defaults for the paper's positioner with 65536-count encoders on the motor
// shafts and a 7.2 V driver:
//   horizontal  a = 0.46819 1/s, b = 2.0850 deg/s^2/V (gear 50:200)
//   vertical    a = 1.29782 1/s, b = 1.4748 deg/s^2/V (gear 100:70)
// (b = Kt/(Ra Jm) x gear ratio x 180/pi). A constant, computed by the
// compiler (in flash on the Cortex-M4, not code that builds it), and a copy.
extern const FirmwareConfig kDefaultFirmwareConfig;
FirmwareConfig default_firmware_config();

// PID settings for a given model and closed-loop poles: the loop around
// b / (s (s + a)) gets the characteristic polynomial s^2 + 2 zeta wn s + wn^2:
//   K = wn^2 / b, Td = (2 zeta wn - a) / (b K).
// wn in rad/s x 1000 (milli), zeta x 1000, so no floating point is needed.
PidConfig servo_pid_for(const AxisModel& model, int32_t wn_mrad_s, int32_t zeta_milli, int32_t ti_ms, Q16_16 supply_v);

}  // namespace aa::fw
