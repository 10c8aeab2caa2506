#pragma once
// Runs the operator's commands once the command port has decoded and
// validated them (commands.hpp): against the faults now active (only moves
// away from a pressed limit, no alignment while a fault is active), then on
// the motion sequencer, the servos, the alignment supervisor, the RSL
// monitor and the fault monitor. Its answer is the ack's reason. It keeps
// the parameters an operator set (params.hpp) in the parameter store, and
// puts them in force again at boot (restore()).
#include "aa/fw/alignment.hpp"
#include "aa/fw/axis_servo.hpp"
#include "aa/fw/commands.hpp"
#include "aa/fw/fault_monitor.hpp"
#include "aa/fw/motion_sequencer.hpp"
#include "aa/fw/param_store.hpp"
#include "aa/fw/params.hpp"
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
    ParamStore& store;
  };
  explicit CommandHandler(const Parts& parts) : p_(parts) {}

  void configure(const CommandLimits& limits) { limits_ = limits; }
  // After the parts are configured: the stored parameters into force, each
  // group (a servo's gains, the thresholds, the expected RSL) whole or not
  // at all. A store that is blank, corrupt, of another version, or whose
  // group the parts refuse leaves the configuration's values.
  void restore();
  // Runs a command the decoder accepted. nullptr: it ran; otherwise why it
  // did not (a static string, the ack's reason). A CLEAR_FAULT leaves its
  // fault events in the fault monitor for the caller to send.
  AckReason run(const Command& command);

  // A parameter's value in force now.
  int32_t param_value(ParamId id) const;
  // What the store held at restore(), or its last write.
  ParamStoreState param_store() const { return store_state_; }

 private:
  AckReason fault_refusal(const Command& command) const;
  AckReason clear_fault();
  void values_in_force(int32_t (&values)[kParamCount]) const;
  AckReason apply_group(std::size_t group, const int32_t (&values)[kParamCount]);
  AckReason set_params(const int32_t (&values)[kParamCount], uint32_t changed);

  Parts p_;
  CommandLimits limits_{};
  StoredParams stored_{};  // as in the store: what operators set and is in force
  ParamStoreState store_state_ = ParamStoreState::blank;
};

}  // namespace aa::fw
