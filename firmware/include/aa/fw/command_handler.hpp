#pragma once
// Runs the operator's commands once the command port has decoded and
// validated them (commands.hpp): against the faults now active (only moves
// away from a pressed limit, no alignment while a fault is active), then on
// the motion sequencer, the servos, the alignment supervisor, the RSL
// monitor and the fault monitor. Its answer is the ack's reason.
#include "aa/fw/alignment.hpp"
#include "aa/fw/axis_servo.hpp"
#include "aa/fw/commands.hpp"
#include "aa/fw/fault_monitor.hpp"
#include "aa/fw/motion_sequencer.hpp"
#include "aa/fw/relay_switch.hpp"
#include "aa/fw/rsl_monitor.hpp"
#include "aa/hal/clock.hpp"
#include "aa/hal/relay.hpp"

namespace aa::fw {

class CommandHandler {
 public:
  struct Parts {
    AlignmentSupervisor& align;
    MotionSequencer& motion;
    AxisServo (&servos)[hal::kAxisCount];
    RslMonitor& rsl;
    FaultMonitor& faults;
    RelaySwitch& relay;
    hal::RelayContactSense& relay_contact;  // CLEAR_FAULT of a relay fault reads the contact
    const hal::TickClock& clock;
  };
  explicit CommandHandler(const Parts& parts) : p_(parts) {}

  void configure(const CommandLimits& limits) { limits_ = limits; }
  // Runs a command the decoder accepted. nullptr: it ran; otherwise why it
  // did not (a static string, the ack's reason). A CLEAR_FAULT leaves its
  // fault events in the fault monitor for the caller to send.
  const char* run(const Command& command);

 private:
  const char* fault_refusal(const Command& command) const;
  const char* clear_fault();

  Parts p_;
  CommandLimits limits_{};
};

}  // namespace aa::fw
