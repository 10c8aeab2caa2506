#pragma once
// Everything the firmware may touch, handed to it in one struct at start-up.
// A board port implements each interface once (see README "Porting the HAL").
#include "aa/hal/byte_port.hpp"
#include "aa/hal/clock.hpp"
#include "aa/hal/cycle_counter.hpp"
#include "aa/hal/encoder.hpp"
#include "aa/hal/holding_brake.hpp"
#include "aa/hal/limit_switches.hpp"
#include "aa/hal/motor_driver.hpp"
#include "aa/hal/nv_storage.hpp"
#include "aa/hal/relay.hpp"
#include "aa/hal/rsl_adc.hpp"
#include "aa/hal/watchdog.hpp"

namespace aa::hal {

struct Board {
  TickClock& clock;
  CycleCounter& cycles;
  QuadratureEncoders& encoders;
  MotorDriver& motor;
  RelayCoil& relay_coil;
  RelayContactSense& relay_contact;
  RslAdc& rsl;
  LimitSwitches& limits;
  NvStorage& nv;
  TelemetryPort& telemetry;
  CommandPort& commands;
  Watchdog& watchdog;
  HoldingBrake& brake;
};

}  // namespace aa::hal
