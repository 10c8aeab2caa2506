#pragma once
// Software in the loop: the real firmware (aa::fw::Firmware) running on the
// simulator's board (aa::hal_sim::SimBoard) inside the simulated world. The
// host delivers scheduled and live operator commands to the firmware's command
// port as LCM-encoded aamsg.command_t, and hands out what the firmware sends.
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "aa/fw/config.hpp"
#include "aa/fw/firmware.hpp"
#include "aa/hal_pil/wire.hpp"
#include "aa/hal_sim/sim_board.hpp"
#include "aa/pil/pil_link.hpp"
#include "aa/sim/scenario.hpp"
#include "aa/sim/world.hpp"
#include "aamsg/command_t.hpp"

namespace aa::sil {

// The firmware configuration an installer would load for this scenario's
// mount: the encoder scale and gears, the identified model of each axis (from
// the motor parameters), the relay's datasheet timing; gains and limits are
// the firmware's defaults.
fw::FirmwareConfig firmware_config_for(const sim::ScenarioConfig& scenario);

// The LCM command a [[command]] entry stands for.
aamsg::command_t to_command(const sim::CommandEntry& entry, int32_t seq);

class FirmwareHost {
 public:
  // The firmware's tick work is measured in host time on one tick in this
  // many (the summary's host.firmware_tick_work_max_us is their worst).
  static constexpr uint64_t kHostTimedEveryTicks = 61;

  // start_ticks, start_cycles: the board's counters at power-on (SimBoard).
  FirmwareHost(sim::World& world, const fw::FirmwareConfig& config, uint32_t start_ticks = 0, uint32_t start_cycles = 0);
  // Processor in the loop: the same, with the firmware on the Cortex-M4
  // image under QEMU (aa-sim --board qemu), served this host's board over
  // the link; everything else (commands, power, faults, watchdog) as above.
  struct Pil {
    pil::QemuOptions qemu;
    uint32_t corrupt_every = 0;  // damage every Nth tick request (tests of the link's checks)
  };
  FirmwareHost(sim::World& world, const fw::FirmwareConfig& config, const Pil& pil);

  // false if the firmware refused its configuration (it then never drives).
  bool ok() const { return init_error_.ok(); }
  // Why it refused it (ok() when it did not).
  const fw::ConfigError& init_error() const { return init_error_; }

  // One step of the world with the firmware in it, the sequence every
  // simulation loop runs: drops the frames of the step before; delivers the
  // scenario's commands that are due, carries out its power losses (and
  // brownout faults; overlapping ones merge into one outage, from the first
  // start to the last end), its overrun faults and the watchdog, and ticks
  // the firmware at its 1 kHz rate; then steps the world. Returns the frames
  // the firmware sent during this step (channel, LCM bytes), valid until the
  // next step(); telemetry() is the same list.
  std::vector<hal_sim::Frame>& step();
  // The supply as the firmware has it for the step to come (and the one just run).
  bool powered() const { return power_back_s_ < 0; }
  // Firmware restarts so far: after power losses, and by the watchdog.
  int restarts() const { return restarts_; }
  int watchdog_resets() const { return watchdog_resets_; }

  // A fault event decided during the run (t_s >= now): brownout and overrun
  // here, the plant's in the world.
  void inject(const sim::Event& fault);

  // Queues a command for the firmware's command port (bytes as on the wire).
  void send(const aamsg::command_t& command);
  void send_bytes(const uint8_t* data, std::size_t len);

  // Frames the firmware sent in the last step(), or since power-on before the first.
  std::vector<hal_sim::Frame>& telemetry() { return board_.telemetry().pending(); }

  // The running firmware (during a power loss: the one that ran before it).
  // SIL only: under PIL it runs on the image.
  const fw::Firmware& firmware() const { return *firmware_; }
  // What the judge reads of it, on either board.
  hal_pil::Probe probe() const;
  // The link, under PIL (nullptr under SIL).
  const pil::PilLink* pil() const { return pil_.get(); }
  pil::PilLink* pil() { return pil_.get(); }
  hal_sim::SimBoard& board() { return board_; }

 private:
  sim::World& world_;
  hal_sim::SimBoard board_;
  hal::Board hal_board_;
  fw::FirmwareConfig config_;
  std::optional<fw::Firmware> firmware_;  // SIL
  std::unique_ptr<pil::PilLink> pil_;     // PIL
  fw::ConfigError init_error_;
  std::vector<sim::Event> power_losses_;  // sorted by time
  std::size_t next_power_loss_ = 0;
  double power_back_s_ = -1.0;            // >= 0 while the power is off
  std::vector<sim::Event> overruns_;      // overrun faults, sorted by time
  std::size_t next_overrun_ = 0;
  double overrun_end_s_ = -1.0;           // >= 0 while a slow overrun lasts
  bool hung_ = false;                     // the firmware stopped running ticks (until the watchdog)
  int restarts_ = 0;
  int watchdog_resets_ = 0;
  uint64_t steps_per_tick_;
  // The latest tick and its remainder mod kHostTimedEveryTicks: the next
  // tick's remainder follows without a 64-bit division.
  uint64_t timed_tick_ = UINT64_MAX;
  uint64_t timed_phase_ = 0;
  std::vector<sim::CommandEntry> scheduled_;  // sorted by time
  std::size_t next_command_ = 0;
  int32_t next_seq_ = 1;
  std::vector<uint8_t> buffer_;

  FirmwareHost(sim::World& world, const fw::FirmwareConfig& config, uint32_t start_ticks, uint32_t start_cycles,
               const Pil* pil);
  void boot();
  void before_step();
  void restart(hal::ResetCause cause);
  void run_overruns(double now_s, double half_step_s);
};

}  // namespace aa::sil
