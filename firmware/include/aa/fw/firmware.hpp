#pragma once
// The firmware: the task table and the wiring of its parts: the two axis
// servos, the relay switch between them, the motion sequencer
// (motion_sequencer.hpp), the alignment supervisor, the fault monitor, the
// command handler (command_handler.hpp) and the telemetry encoder
// (telemetry_encoder.hpp), run by a fixed-step scheduler.
//
// A board calls tick() from its 1 kHz timer (or its main loop paced by it);
// everything the firmware does happens inside tick(), through hal::Board.
// The task table is kFirmwareTasks in firmware.cpp.
#include <array>
#include <cstdint>

#include "aa/fw/alignment.hpp"
#include "aa/fw/axis_servo.hpp"
#include "aa/fw/command_handler.hpp"
#include "aa/fw/commands.hpp"
#include "aa/fw/config.hpp"
#include "aa/fw/config_error.hpp"
#include "aa/fw/fault_monitor.hpp"
#include "aa/fw/motion_sequencer.hpp"
#include "aa/fw/nv_position.hpp"
#include "aa/fw/param_store.hpp"
#include "aa/fw/relay_switch.hpp"
#include "aa/fw/rsl_monitor.hpp"
#include "aa/fw/scheduler.hpp"
#include "aa/fw/telemetry_encoder.hpp"
#include "aa/hal/board.hpp"

namespace aa::fw {

class Firmware final {
 public:
  static constexpr std::size_t kTaskCount = 4;
  // The command task (every 10 ms) takes at most kFramesPerRun frames, and
  // only while the telemetry queue has room for their acks beyond
  // kTelemetryReserveFrames; it runs at most kCommandsPerRun of them and
  // answers the others BUSY. Frames it does not take wait in the port. So
  // every frame gets exactly one ack, and at most 1600 commands/s run.
  static constexpr std::size_t kCommandsPerRun = 16;
  static constexpr std::size_t kFramesPerRun = 64;
  static constexpr std::size_t kTelemetryReserveFrames = 8;

  explicit Firmware(hal::Board& board);

  // Once, before the first tick(). On a bad configuration, the first rule it
  // breaks (part, field, reason, value, bound; ok() when accepted), and the
  // bridge stays in coast and tick() does nothing. Never inlined: its frame
  // (1 KiB on the Cortex-M4, the checks' records) is the stack's only while
  // it runs, not for good in the caller's (main's) frame under every tick.
  [[gnu::noinline]] ConfigError init(const FirmwareConfig& config);
  // What init() would say about config, without touching anything.
  static ConfigError check_config(const FirmwareConfig& config);
  void tick();

  Motion motion() const { return sequencer_.motion(); }
  const AxisServo& servo(hal::Axis axis) const { return servos_[hal::index(axis)]; }
  const RelaySwitch& relay() const { return relay_; }
  const Scheduler<Firmware, kTaskCount>& scheduler() const { return scheduler_; }
  DriveCommand drive() const { return drive_; }
  uint32_t commands_rejected() const { return commands_rejected_; }
  uint32_t commands_busy() const { return commands_busy_; }
  const AlignmentSupervisor& alignment() const { return align_; }
  const RslMonitor& rsl() const { return rsl_; }
  const FaultMonitor& faults() const { return faults_; }
  const CommandHandler& commands() const { return commands_; }

  // The tasks (public for the task table; a board calls only tick()).
  void servo_task();
  void align_task();
  void command_task();
  void telemetry_task();

 private:
  DriveCommand drive_for(Q16_16 volts) const;
  Q16_16 volts_of(DriveCommand drive) const;
  void watch_faults();
  void send_fault_events();
  bool brake_released() const;

  hal::Board& board_;
  // What the tasks read of the FirmwareConfig after init(); each module keeps
  // its own part (the whole config held here took 476 B of RAM).
  Q16_16 supply_v_{};
  CommandLimits command_limits_{};
  bool configured_ = false;
  AxisServo servos_[hal::kAxisCount];
  RelaySwitch relay_;
  RslMonitor rsl_;
  NvPosition nv_position_;
  ParamStore param_store_;
  FaultMonitor faults_;
  MotionSequencer sequencer_;
  AlignmentSupervisor align_;
  CommandHandler commands_;
  TelemetryEncoder telemetry_;
  AlignMode mode_before_fault_ = AlignMode::monitor;  // the supervisor's, to restore an operator's hold or manual
  Scheduler<Firmware, kTaskCount> scheduler_;
  DriveCommand drive_{};
  uint32_t commands_rejected_ = 0;
  uint32_t commands_busy_ = 0;
};

}  // namespace aa::fw
