#pragma once
// The SPDT relay that routes the one H-bridge to the horizontal pair (coil off,
// NC) or the vertical motor (coil on, NO), switched so that the contacts never
// make or break current. docs/relay_switch.md has the diagram, the timing and
// the reasons behind each choice.
//
// The relay switch owns the coil and reads the contact feedback and the encoder
// of the connected axis. It does not write the motor driver: the caller hands
// it the drive command it wants for selected() each tick, and writes exactly
// what update() returns:
//
//   const DriveCommand out = relay.update(servo_command);
//   board.motor.set_output(out.mode, out.duty_q15);
//
// States (update() is called once per tick at Config::tick_hz):
//
//   state         update() returns                leaves when                              to
//   unconfigured  coast; nothing read or written  init() accepts the Config                starting
//   starting      coast                           coast_ms of coast: coil off (rest)       transferring(q1)
//   ready         the request                     target != selected, last output drives   ramp_down
//                                                 target != selected, it did not           braking
//   ramp_down     the request capped by a linear  the duty reaches 0 (by the ramp_ms-th    braking
//                 ramp to 0, never increasing     tick)
//   braking       brake                           (stopped or stop_timeout_ms) and the     coasting
//                                                 dwell is over when coasting ends
//   coasting      coast                           coast_ms of coast: coil to target        transferring
//   transferring  coast                           >= operate|release + bounce and the      ready
//                                                 last stable_reads reads are the target
//                                                 not so by then + settle_margin_ms        fault
//   fault         coast; coil off after coast_ms  clear_fault()                            starting
//
//   ramp_down, braking, coasting: target back to selected (coil not changed yet)  -> ready
//   ready, ramp_down, braking, coasting: contact read != selected (one raw read)  -> fault
//   The tick that enters ready returns coast: its request was computed before
//   the caller could see ready() and the new selected().
//
// A coil change is only ever made after coast_ms of consecutive coast outputs
// and, except for the de-energize on a fault, at least min_dwell_ms after the
// previous one.
#include <cstdint>

#include "aa/fw/config_error.hpp"
#include "aa/hal/encoder.hpp"
#include "aa/hal/motor_driver.hpp"
#include "aa/hal/relay.hpp"
#include "aa/hal/status.hpp"

namespace aa::fw {

// What the bridge should do during one tick (the arguments of MotorDriver::set_output).
struct DriveCommand {
  hal::DriveMode mode = hal::DriveMode::coast;
  uint16_t duty_q15 = 0;  // 0 .. hal::kDutyFullQ15; forward/reverse only (0 otherwise)

  friend constexpr bool operator==(const DriveCommand&, const DriveCommand&) = default;
};

class RelaySwitch {
 public:
  // Every duration is rounded up to whole ticks, so each one is a minimum.
  struct Config {
    /** Rate of update() calls, Hz; 100 .. 100000. */
    uint32_t tick_hz = 1000;
    /** Full duty to zero during a switch, ms; >= 1. Limits the di/dt and the jolt. */
    uint32_t ramp_ms = 20;
    /** The connected motor counts as stopped below this encoder rate, counts/s. */
    uint32_t stop_rate_counts_per_s = 100;
    /** Over this window, ms; stop_rate x window must be >= 1 count (one count of dither at rest). */
    uint32_t stop_window_ms = 50;
    /** Longest wait in brake for the motor to stop, ms; >= stop_window_ms. After it the
        switch proceeds: in coast no current flows through the contact even if the
        motor still turns (its back-EMF only appears across the open bridge). */
    uint32_t stop_timeout_ms = 500;
    /** Bridge in coast before the contact breaks, ms; >= 1. Lets the winding current
        decay through the bridge diodes (L/R) so the contact breaks no current. */
    uint32_t coast_ms = 2;
    /** Coil on until NO makes, ms; >= 1 (Omron G5V-2 class: 7 ms max). */
    uint32_t operate_ms = 7;
    /** Coil off until NC makes, ms; >= 1 (G5V-2 class: 3 ms max). */
    uint32_t release_ms = 3;
    /** Contact chatter after the first make, ms (G5V-2 class: ~1 ms). */
    uint32_t bounce_ms = 1;
    /** Extra time after operate|release + bounce before a transfer is a fault, ms. */
    uint32_t settle_margin_ms = 5;
    /** Consecutive reads of the new contact before the drive is enabled;
        1 .. settle margin in ticks + 1 (so that a relay within the datasheet passes). */
    uint32_t stable_reads = 3;
    /** Minimum time between two coil changes (relay wear), ms. */
    uint32_t min_dwell_ms = 200;
  };

  enum class State : uint8_t {
    unconfigured,  // before a successful init(): coast, coil untouched
    starting,      // coast, then coil off (rest position, horizontal)
    ready,         // contact verified on selected(): the request passes
    ramp_down,     // switch requested: duty ramping to zero
    braking,       // brake until the motor has stopped (or timeout) and the dwell allows
    coasting,      // bridge off before the contact breaks
    transferring,  // coil changed: waiting for the new contact, bounce and stable reads
    fault,         // see fault(); coast until clear_fault()
  };

  enum class Fault : uint8_t {
    none,
    contact_lost,     // feedback left the selected contact with no transfer in progress
    contact_welded,   // after the transfer window the feedback reads the other contact
    transfer_failed,  // after the window it reads open or still bounces: open coil or contact
  };

  enum class RequestResult : uint8_t {
    accepted,   // the target changed: a switch starts (or the one under way is cancelled)
    no_change,  // already the target (selected, or a switch to it is under way)
    refused,    // unconfigured, in fault, or not an axis
  };

  RelaySwitch(hal::RelayCoil& coil, hal::RelayContactSense& contact, hal::QuadratureEncoders& encoders)
      : coil_(coil), contact_(contact), encoders_(encoders) {}

  // Once, at start-up. out_of_range on a nonsense config or a second call
  // (nothing changes). Then (starting) the coil is turned off after coast_ms of
  // coast and the switch becomes ready on q1 once NC is verified. The coil
  // state before a reset is unknown, so the dwell runs from that write.
  hal::Status init(const Config& config);
  // The rule config breaks first (field, reason, value, bound), or none.
  static ConfigError check_config(const Config& config);

  // Route the driver to axis. The latest request wins: one arriving during a
  // transfer is carried out after it (with the dwell); one back to selected()
  // before the coil has changed cancels the switch.
  RequestResult request(hal::Axis axis);

  // One tick: reads the contact and the connected encoder, may change the coil,
  // and returns the command to write to the motor driver this tick. requested is
  // the caller's command for selected(); unknown modes read as coast and the
  // duty is clamped to kDutyFullQ15.
  DriveCommand update(DriveCommand requested);

  // In fault: fault() becomes none and the switch goes back to starting (coil
  // off, verify NC, ready on q1, target q1); a fault that persists is detected
  // again there. Does nothing in any other state.
  void clear_fault();

  State state() const { return state_; }
  Fault fault() const { return fault_; }
  // The axis whose contact was last verified (during a switch, the old one).
  hal::Axis selected() const { return selected_; }
  // The axis the switch is working towards.
  hal::Axis target() const { return target_; }
  // The request reaches selected() from the next update() on.
  bool ready() const { return state_ == State::ready; }
  // Coil changes commanded since init().
  uint32_t switches() const { return switches_; }
  // Switches that left braking on stop_timeout_ms instead of a stopped motor.
  uint32_t stop_timeouts() const { return stop_timeouts_; }

 private:
  struct Ticks {
    uint32_t ramp = 0;
    uint32_t stop_window = 0;
    uint32_t stop_timeout = 0;
    uint32_t coast = 0;
    uint32_t operate = 0;
    uint32_t release = 0;
    uint32_t bounce = 0;
    uint32_t settle_margin = 0;
    uint32_t min_dwell = 0;
  };

  void enter(State state);
  void enter_fault(Fault fault);
  void begin_transfer(hal::Axis to, uint32_t travel_ticks);
  void command_coil(bool energized);
  bool rest_coil();
  void track_stop();
  bool cancelled();
  DriveCommand start_switch(DriveCommand requested);
  DriveCommand ramp(DriveCommand requested);
  DriveCommand on_braking();
  DriveCommand on_coasting();
  DriveCommand on_transferring(hal::RelayContact contact);

  hal::RelayCoil& coil_;
  hal::RelayContactSense& contact_;
  hal::QuadratureEncoders& encoders_;

  Config config_{};
  Ticks ticks_{};
  uint32_t stop_threshold_counts_ = 0;

  State state_ = State::unconfigured;
  Fault fault_ = Fault::none;
  hal::Axis selected_ = hal::Axis::q1;
  hal::Axis target_ = hal::Axis::q1;
  bool coil_on_ = false;

  uint32_t state_ticks_ = 0;   // update() calls since the one that entered state_
  uint32_t since_coil_ = 0;    // update() calls since the last coil change
  uint32_t coast_run_ = 0;     // consecutive coast outputs before this update()
  DriveCommand last_out_{};    // what the previous update() returned
  uint16_t ramp_from_duty_ = 0;
  hal::DriveMode ramp_mode_ = hal::DriveMode::coast;

  // Stop detector: still_ticks_ counts updates with the position within
  // stop_threshold_counts_ of anchor_counts_; 0 while the anchor is invalid
  // (after a read error or a transfer).
  bool anchor_valid_ = false;
  int32_t anchor_counts_ = 0;
  uint32_t still_ticks_ = 0;

  // transferring
  hal::Axis transfer_to_ = hal::Axis::q1;
  uint32_t settle_ticks_ = 0;  // operate|release + bounce
  uint32_t stable_count_ = 0;

  uint32_t switches_ = 0;
  uint32_t stop_timeouts_ = 0;
};

}  // namespace aa::fw
