#pragma once
// The firmware's telemetry as LCM records (lcmtypes/*.lcm, lcm-gen's C
// encoders, no heap), each sent as one frame on its channel of the
// telemetry port: command acks, alignment and fault events, and the 20 Hz
// status records. Time stamps (utime, us) are the board clock's ticks x 1000.
#include <cstdint>

#include "aa/fw/alignment.hpp"
#include "aa/fw/axis_servo.hpp"
#include "aa/fw/fault_monitor.hpp"
#include "aa/fw/motion_sequencer.hpp"
#include "aa/fw/param_store.hpp"
#include "aa/fw/relay_switch.hpp"
#include "aa/fw/rsl_monitor.hpp"
#include "aa/hal/byte_port.hpp"
#include "aa/hal/clock.hpp"

namespace aa::fw {

// The parameter a GET_PARAM's or SET_PARAM's ack is about, and its value in force.
struct AckParam {
  int16_t id = -1;  // -1: not about a parameter
  int32_t value = 0;
};

class TelemetryEncoder {
 public:
  // What the status records report, as the firmware has it now.
  struct Status {
    Motion motion;
    const RelaySwitch& relay;
    const AxisServo (&servos)[hal::kAxisCount];
    int32_t drive_mv;
    uint32_t tick_work_max_us;
    uint32_t commands_rejected;
    uint32_t commands_busy;
    uint32_t commands_lost;
    const AlignmentSupervisor& align;
    const RslMonitor& rsl;
    const FaultMonitor& faults;
    bool brake_released;
    ParamStoreState param_store;
  };


  TelemetryEncoder(hal::TelemetryPort& port, const hal::TickClock& clock) : port_(port), clock_(clock) {}

  // command_ack_t; result is one of its RESULT_* codes, reason none when
  // accepted. The records' texts are left empty: the host fills them from
  // the codes (aa/ground/reason_text.hpp).
  void ack(int32_t seq, int8_t kind, int8_t result, AckReason reason, const AckParam& param = {});
  // align_event_t: a mode change, with the level and the angles it happened at.
  void align_event(const AlignmentSupervisor::Event& event, int32_t rsl_cdbm, const int32_t (&q_mdeg)[hal::kAxisCount]);
  // fault_event_t: a fault raised or cleared (time stamped at its detection).
  void fault_event(const FaultMonitor::Event& event);
  // servo_status_t, align_status_t and fault_status_t, in that order.
  void status(const Status& s);

 private:
  void fault_status(const FaultMonitor& faults, bool brake_released);

  hal::TelemetryPort& port_;
  const hal::TickClock& clock_;
};

}  // namespace aa::fw
