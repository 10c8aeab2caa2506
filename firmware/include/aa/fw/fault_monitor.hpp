#pragma once
// Fault monitor: the one place that decides whether the mount is healthy.
// It holds the fault set (a bitmask of FaultKind), runs the detection rules
// on what the servo tick and the RSL task saw, applies the latching policy
// and queues one event per fault raised or cleared. It commands nothing: the
// firmware reads blocks_motion() / allows_drive() and puts the mount in its
// safe state (drive braked, relay left alone, alignment stopped, holding
// brake engaged). docs/faults.md has the table of rules, bounds and clearing.
//
// Rules (parameters in Config, time in ms rounded up to ticks):
//   stall     the driven axis got |drive| >= stall_drive_mv for a whole
//             stall_window_ms and travelled (sum of |count steps|) fewer than
//             stall_min_counts: a jam, or an encoder that stopped counting.
//   encoder   a step of more than jump_counts_per_tick in one tick (twice the
//             model's top speed at full supply, plus 2 counts of
//             quantization); or, over direction_window_ms of |drive| >=
//             stall_drive_mv in one direction, counts running the other way
//             and faster in the second half of the window than in the first
//             (braking slows down, a reversed encoder speeds up); or more
//             than encoder_read_errors consecutive failed reads.
//   limit     a limit switch pressed, or an encoder angle beyond the soft
//             limit by more than overtravel_mdeg; remembers the side: only
//             motion away from it is allowed.
//   relay     the relay state machine is in fault (contact feedback disagrees
//             with the coil: lost, welded, transfer failed).
//   rsl_sensor the RSL monitor's status is not ok (stale, rail, read error)
//             for rsl_invalid_ms, or new samples keep one identical code for
//             rsl_stuck_ms (long enough that the reading's noise would have
//             moved it by a code; the host derives it from the step and the
//             noise) away from the ends of the ODU's range (where it clips).
//   overrun   overrun_ticks consecutive ticks whose measured work exceeded
//             overrun_slot_us.
//   brownout, watchdog: the reset cause at start-up.
// Latched (stall, encoder, relay): until a CLEAR_FAULT that clear() accepts.
// Transient (the rest): cleared clear_hold_ms after the cause was last seen
// (boot_hold_ms after start-up for brownout and watchdog).
#include <array>
#include <cstddef>
#include <cstdint>

#include "aa/fw/axis_servo.hpp"
#include "aa/fw/config_error.hpp"
#include "aa/fw/relay_switch.hpp"
#include "aa/fw/rsl_monitor.hpp"
#include "aa/hal/relay.hpp"
#include "aa/hal/rsl_adc.hpp"
#include "aa/hal/status.hpp"
#include "aa/hal/watchdog.hpp"

namespace aa::fw {

// Values as in aamsg.fault_event_t (KIND_*).
enum class FaultKind : uint8_t { stall, encoder, limit, relay, rsl_sensor, brownout, overrun, watchdog };
inline constexpr std::size_t kFaultKinds = 8;

constexpr uint32_t fault_bit(FaultKind kind) { return 1u << static_cast<uint32_t>(kind); }

// Which rule fired (aamsg.fault_event_t DETAIL_*).
enum class FaultDetail : uint8_t {
  none, encoder_jump, encoder_direction, encoder_read, limit_switch, limit_soft,
  relay_lost, relay_welded, relay_transfer, rsl_stale, rsl_rail, rsl_read, rsl_stuck,
};

inline constexpr uint32_t kLatchedFaults = fault_bit(FaultKind::stall) | fault_bit(FaultKind::encoder) |
                                           fault_bit(FaultKind::relay);
// Nothing may drive while one of these is active (a limit fault forbids only
// the direction of its end; an RSL sensor fault stops only the alignment).
inline constexpr uint32_t kMotionFaults = kLatchedFaults | fault_bit(FaultKind::overrun) |
                                          fault_bit(FaultKind::brownout) | fault_bit(FaultKind::watchdog);

const char* fault_name(FaultKind kind);

struct AxisSense {
  bool counts_ok = false;  // read_counts returned ok
  int32_t counts = 0;      // free-running counts (when ok)
  int32_t angle_mdeg = 0;  // encoder angle
};

// What one servo tick saw.
struct MotionSense {
  AxisSense axis[hal::kAxisCount];
  hal::Axis driven_axis = hal::Axis::q1;  // where the relay routes the bridge
  int32_t drive_mv = 0;                   // signed bridge voltage of the previous tick (0 brake / coast)
  uint8_t limits_pressed = 0;             // hal::kLimit* bits
  RelaySwitch::Fault relay_fault = RelaySwitch::Fault::none;
  uint32_t last_tick_us = 0;              // measured work of the previous tick
};

class FaultMonitor {
 public:
  struct Config {
    /** Rate of update() calls and of the tick clock, Hz; 100 .. 100000. */
    uint32_t tick_hz = 1000;
    /** Stall and direction rules watch the drive from this voltage on, mV; > 0. */
    int32_t stall_drive_mv = 3000;
    /** Stall window, ms; 1 .. 60000. */
    uint32_t stall_window_ms = 200;
    /** Fewer counts of travel than this in the window is a stall, per axis; >= 1. */
    uint32_t stall_min_counts[hal::kAxisCount] = {20, 4};
    /** Direction window, ms; 2 .. 60000. */
    uint32_t direction_window_ms = 100;
    /** Counts against the drive needed over the window, per axis; >= 2. */
    uint32_t direction_min_counts[hal::kAxisCount] = {20, 4};
    /** Consecutive failed encoder reads tolerated, ticks. */
    uint32_t encoder_read_errors = 5;
    /** Beyond the soft limit by more than this is a limit fault, mdeg; >= 0. */
    int32_t overtravel_mdeg = 500;
    /** RSL status not ok this long is a sensor fault, ms; 1 .. 60000. */
    uint32_t rsl_invalid_ms = 500;
    /** One identical code this long (samples arriving) is a stuck sensor, ms;
        0 (off: a reading without noise cannot be told from a steady link) .. 600000. */
    uint32_t rsl_stuck_ms = 1000;
    /** A tick's work slot, us (the 1 kHz tick: 1000). */
    uint32_t overrun_slot_us = 1000;
    /** Consecutive ticks over the slot that make an overrun fault; >= 1. One
        is not enough: a host preempting the process stretches a single tick. */
    uint32_t overrun_ticks = 3;
    /** A transient fault clears this long after its cause was last seen, ms; <= 600000. */
    uint32_t clear_hold_ms = 1000;
    /** Brownout and watchdog faults hold the mount braked this long after start-up, ms; <= 600000. */
    uint32_t boot_hold_ms = 500;
  };

  // Per axis, from the servo configuration (fault_limits_for).
  struct AxisLimits {
    uint32_t jump_counts_per_tick = 0;  // > 0
    int32_t soft_limit_mdeg = 0;        // > 0
  };

  struct Event {
    FaultKind kind;
    bool raised;
    int8_t axis;  // -1: not an axis fault
    FaultDetail detail;
    uint32_t tick;  // clock tick of the detection or clearing
    uint32_t active_mask;
  };

  struct Record {
    uint32_t raised = 0;     // times raised since start-up (saturating)
    uint32_t last_tick = 0;  // clock tick of the last raise
    int8_t axis = -1;
    FaultDetail detail = FaultDetail::none;
  };

  static constexpr std::size_t kEventQueue = 16;

  // out_of_range on a nonsense config (nothing changes).
  hal::Status configure(const Config& config, const AxisLimits (&axes)[hal::kAxisCount]);
  // The rule config (or an axis' limits) breaks first, or none.
  static ConfigError check_config(const Config& config, const AxisLimits (&axes)[hal::kAxisCount]);
  // Once, at start-up: a brownout or watchdog reset is a fault of its own.
  void boot(hal::ResetCause cause, uint32_t now_ticks);
  // Every servo tick.
  void update(const MotionSense& sense, uint32_t now_ticks);
  // Every RSL task run, after RslMonitor::update with the same read: its
  // status, and whether its latest sample is clipped at an end of the
  // detector's range (RslMonitor::clipped(): held there legitimately).
  void update_rsl(const hal::RslSample& sample, hal::Status read_status, RslStatus status, bool clipped, uint32_t now_ticks);

  // CLEAR_FAULT: clears the latched faults. nullptr when done, else why not
  // (nothing latched, or a cause that can be seen at rest persists:
  // contact feedback not at the coil's rest contact, encoder reads failing).
  AckReason clear(hal::RelayContact contact_now, uint32_t now_ticks);

  uint32_t active() const { return active_; }
  bool is_active(FaultKind kind) const { return (active_ & fault_bit(kind)) != 0; }
  bool blocks_motion() const { return (active_ & kMotionFaults) != 0; }
  // Whether the axis may be driven now, heading for +q (+1), -q (-1) or
  // holding (0).
  bool allows_drive(hal::Axis axis, int heading) const;
  // The limit side of an axis: +1 high, -1 low, 0 none (while the limit fault is active).
  int limit_side(hal::Axis axis) const { return limit_side_[hal::index(axis)]; }
  const Record& record(FaultKind kind) const { return records_[static_cast<std::size_t>(kind)]; }

  bool pop_event(Event& event);

 private:
  struct AxisState {
    bool has_counts = false;
    int32_t last_counts = 0;
    uint32_t read_error_run = 0;
    uint32_t stall_ticks = 0;
    uint32_t stall_path_counts = 0;
    int direction_sign = 0;
    uint32_t direction_ticks = 0;
    int32_t direction_start = 0;
    int32_t direction_half = 0;
  };

  void raise(FaultKind kind, int8_t axis, FaultDetail detail, uint32_t now_ticks);
  void push(FaultKind kind, bool raised, int8_t axis, FaultDetail detail, uint32_t now_ticks);
  void check_encoder(std::size_t i, const AxisSense& a, uint32_t now_ticks);
  void check_drive(std::size_t i, const AxisSense& a, int32_t drive_mv, uint32_t now_ticks);
  void check_limits(const MotionSense& sense, uint32_t now_ticks);
  void expire_transients(uint32_t now_ticks);

  Config config_{};
  AxisLimits axes_[hal::kAxisCount]{};
  bool configured_ = false;
  uint32_t active_ = 0;
  std::array<bool, kFaultKinds> cause_{};         // transient causes seen in the latest check
  std::array<uint32_t, kFaultKinds> quiet_ticks_{};  // ticks since a transient cause was last seen
  std::array<Record, kFaultKinds> records_{};
  AxisState axis_state_[hal::kAxisCount]{};
  int limit_side_[hal::kAxisCount] = {0, 0};
  uint32_t overrun_run_ = 0;
  // RSL sensor.
  bool rsl_have_code_ = false;
  uint16_t rsl_last_code_ = 0;
  uint32_t rsl_last_seq_ = 0;
  uint32_t rsl_code_since_ = 0;     // clock tick the current code was first seen
  bool rsl_invalid_ = false;
  uint32_t rsl_invalid_since_ = 0;  // clock tick the status left ok
  std::array<Event, kEventQueue> events_{};
  std::size_t event_head_ = 0;
  std::size_t event_count_ = 0;
};

// The servo's top speed at full supply (its model b u / a) in encoder counts
// per tick, doubled and 2 counts added: no real step is larger. And its soft limit.
FaultMonitor::AxisLimits fault_limits_for(const ServoConfig& servo, Q16_16 supply_v, uint32_t tick_hz);

}  // namespace aa::fw
