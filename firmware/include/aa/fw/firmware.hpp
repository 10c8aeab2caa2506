#pragma once
// The firmware: the two axis servos, the relay switch between them, the
// motion sequencer (one axis at a time, the relay switched as rarely as
// possible), command handling and telemetry, run by a fixed-step scheduler.
//
// A board calls tick() from its 1 kHz timer (or its main loop paced by it);
// everything the firmware does happens inside tick(), through hal::Board.
// The task table is kFirmwareTasks in firmware.cpp.
#include <array>
#include <cstdint>

#include "aa/fw/alignment.hpp"
#include "aa/fw/axis_servo.hpp"
#include "aa/fw/commands.hpp"
#include "aa/fw/config.hpp"
#include "aa/fw/config_error.hpp"
#include "aa/fw/fault_monitor.hpp"
#include "aa/fw/nv_position.hpp"
#include "aa/fw/relay_switch.hpp"
#include "aa/fw/rsl_monitor.hpp"
#include "aa/fw/scheduler.hpp"
#include "aa/hal/board.hpp"

namespace aa::fw {

enum class Motion : uint8_t {
  idle,       // nothing to do
  switching,  // waiting for the relay to route the driver to the next leg's axis
  moving,     // the leg's servo is moving to its target
};

class Firmware final : public MotionPort {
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
  // bridge stays in coast and tick() does nothing.
  ConfigError init(const FirmwareConfig& config);
  // What init() would say about config, without touching anything.
  static ConfigError check_config(const FirmwareConfig& config);
  void tick();

  Motion motion() const { return motion_; }
  const AxisServo& servo(hal::Axis axis) const { return servos_[hal::index(axis)]; }
  const RelaySwitch& relay() const { return relay_; }
  const Scheduler<Firmware, kTaskCount>& scheduler() const { return scheduler_; }
  DriveCommand drive() const { return drive_; }
  uint32_t commands_rejected() const { return commands_rejected_; }
  uint32_t commands_busy() const { return commands_busy_; }
  const AlignmentSupervisor& alignment() const { return align_; }
  const RslMonitor& rsl() const { return rsl_; }
  const FaultMonitor& faults() const { return faults_; }

  // The tasks (public for the task table; a board calls only tick()).
  void servo_task();
  void align_task();
  void command_task();
  void telemetry_task();

  // MotionPort, for the alignment supervisor.
  bool move_to(const int32_t (&target_mdeg)[2], int32_t max_rate_mdeg_s) override;
  void stop_motion() override;
  bool moving() const override { return motion_ != Motion::idle; }
  bool settling() const override;
  int32_t angle_mdeg(hal::Axis axis) const override;
  hal::Axis connected_axis() const override { return relay_.target(); }
  int32_t rate_to_stop_within_mdeg_s(hal::Axis axis, uint32_t time_ms) const override;
  // Any active fault stops the automatic alignment (docs/faults.md).
  bool fault() const override { return faults_.active() != 0; }

 private:
  struct Leg {
    hal::Axis axis;
    Q16_16 target_deg;
    Q16_16 rate_limit_dps;  // 0: the servo's own cap
  };

  void handle(const DecodedCommand& decoded);
  void start_goto(const Q16_16 (&target_deg)[hal::kAxisCount], Q16_16 rate_limit_dps = Q16_16{});
  void start_leg(hal::Axis axis, Q16_16 target_deg);
  void run_sequencer();
  DriveCommand drive_for(Q16_16 volts) const;
  Q16_16 volts_of(DriveCommand drive) const;
  void send_ack(int32_t seq, int8_t kind, int8_t result, const char* reason);
  void send_event(const AlignmentSupervisor::Event& event);
  void watch_faults();
  void halt();
  bool brake_released() const;
  const char* fault_refusal(const Command& command) const;
  void clear_fault(const char*& reason);
  void send_fault_event(const FaultMonitor::Event& event);
  void send_fault_status();

  hal::Board& board_;
  FirmwareConfig config_{};
  bool configured_ = false;
  AxisServo servos_[hal::kAxisCount];
  RelaySwitch relay_;
  RslMonitor rsl_;
  NvPosition nv_position_;
  AlignmentSupervisor align_;
  FaultMonitor faults_;
  AlignMode mode_before_fault_ = AlignMode::monitor;  // the supervisor's, to restore an operator's hold or manual
  Scheduler<Firmware, kTaskCount> scheduler_;
  Motion motion_ = Motion::idle;
  std::array<Leg, hal::kAxisCount> legs_{};
  std::size_t leg_count_ = 0;
  std::size_t leg_index_ = 0;
  DriveCommand drive_{};
  uint32_t commands_rejected_ = 0;
  uint32_t commands_busy_ = 0;
};

}  // namespace aa::fw
