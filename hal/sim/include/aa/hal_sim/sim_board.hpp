#pragma once
// The host implementation of every HAL interface, on top of the simulated
// World: what a board port does with registers, this does with the plant.
// The sensor imperfections (quantization, noise, lag) live in the plant models;
// this layer only adds what a board adds (a tick counter, a bounded frame queue).
#include <algorithm>
#include <cstdint>
#include <deque>
#include <vector>

#include "aa/hal/board.hpp"
#include "aa/sim/world.hpp"

namespace aa::hal_sim {

inline constexpr uint32_t kFirmwareTickHz = 1000;

struct Frame {
  uint8_t channel;
  std::vector<uint8_t> bytes;
};

class SimClock final : public hal::TickClock {
 public:
  SimClock(const sim::World& world, uint32_t start_ticks);
  uint32_t ticks() const override;
  uint32_t tick_hz() const override { return kFirmwareTickHz; }

 private:
  const sim::World& world_;
  uint32_t start_ticks_;  // a board may boot with any counter value (wrap tests start near 2^32)
  uint64_t steps_per_tick_;  // the world's step is fixed
};

// The host's monotonic clock in nanoseconds: tick work measured in real time.
// Fault injection (overrun): every read adds extra_us, as if the work between
// two reads had taken that much longer.
// The clock can be paused (set_host_timed(false)): it then stands still but
// for the injected extra, and a read costs no clock_gettime (20-50 ns, as
// much as a whole plant step). Resumed, it goes on from where it stood.
class SimCycleCounter final : public hal::CycleCounter {
 public:
  explicit SimCycleCounter(uint32_t start_cycles);
  uint32_t cycles() const override;
  uint32_t cycles_per_us() const override { return 1000; }
  void set_extra_us_per_read(uint32_t extra_us) {
    extra_us_ = extra_us;
    extra_ns_ = uint64_t{extra_us} * 1000u;
  }
  uint32_t extra_us_per_read() const { return extra_us_; }
  void set_host_timed(bool timed);
  bool host_timed() const { return host_timed_; }

 private:
  int64_t host_ns() const;  // host time counted so far (less the pauses)

  uint32_t start_cycles_;  // the value at construction (wrap tests start near 2^32)
  int64_t start_ns_;       // steady clock at construction, plus every pause
  uint32_t extra_us_ = 0;
  bool host_timed_ = true;
  int64_t paused_at_ns_ = 0;       // host_ns() when paused
  uint64_t extra_ns_ = 0;          // added at every read: an overrun fault's slow task
  mutable uint64_t offset_ns_ = 0;
};

// The watchdog's counter lives on the board: the host checks expired() every
// tick and resets the firmware; the reset cause survives the reset.
class SimWatchdog final : public hal::Watchdog {
 public:
  static constexpr uint32_t kTimeoutTicks = 20;  // IWDG reload: 20 ms
  explicit SimWatchdog(const hal::TickClock& clock) : clock_(clock), last_kick_(clock.ticks()) {}
  void kick() override { last_kick_ = clock_.ticks(); }
  hal::ResetCause reset_cause() const override { return cause_; }
  // A reset: the counter restarts and the firmware will read cause.
  void reset(hal::ResetCause cause) {
    cause_ = cause;
    last_kick_ = clock_.ticks();
  }
  bool expired() const { return clock_.ticks() - last_kick_ > kTimeoutTicks; }

 private:
  const hal::TickClock& clock_;
  hal::ResetCause cause_ = hal::ResetCause::power_on;
  uint32_t last_kick_;
};

class SimBrake final : public hal::HoldingBrake {
 public:
  explicit SimBrake(sim::World& world) : world_(world) {}
  void set_released(bool released) override { world_.set_brake_released(released); }

 private:
  sim::World& world_;
};

class SimEncoders final : public hal::QuadratureEncoders {
 public:
  explicit SimEncoders(const sim::World& world) : world_(world) {}
  hal::Status read_counts(hal::Axis axis, int32_t& counts) override;

 private:
  const sim::World& world_;
};

class SimMotorDriver final : public hal::MotorDriver {
 public:
  explicit SimMotorDriver(sim::World& world) : world_(world) {}
  hal::Status set_output(hal::DriveMode mode, uint16_t duty_q15) override;

 private:
  sim::World& world_;
};

class SimRelay final : public hal::RelayCoil, public hal::RelayContactSense {
 public:
  explicit SimRelay(sim::World& world) : world_(world) {}
  void set_energized(bool energized) override { world_.set_relay_coil(energized); }
  hal::RelayContact read_contact() override { return world_.relay_contact(); }

 private:
  sim::World& world_;
};

class SimRslAdc final : public hal::RslAdc {
 public:
  explicit SimRslAdc(const sim::World& world) : world_(world) {}
  hal::Status read(hal::RslSample& sample) override;

 private:
  const sim::World& world_;
};

class SimLimitSwitches final : public hal::LimitSwitches {
 public:
  explicit SimLimitSwitches(const sim::World& world) : world_(world) {}
  uint8_t read_pressed() override { return world_.limit_switches(); }

 private:
  const sim::World& world_;
};

// EEPROM-like storage that outlives a firmware restart (it belongs to the board).
class SimNvStorage final : public hal::NvStorage {
 public:
  explicit SimNvStorage(std::size_t size_bytes = 4096) : bytes_(size_bytes, 0xFF) {}
  std::size_t size_bytes() const override { return bytes_.size(); }
  hal::Status read(std::size_t offset, uint8_t* dst, std::size_t len) override;
  hal::Status write(std::size_t offset, const uint8_t* src, std::size_t len) override;
  uint64_t writes() const { return writes_; }

 private:
  std::vector<uint8_t> bytes_;
  uint64_t writes_ = 0;
};

// Frames the firmware sends, queued until the host drains them to LCM. The
// board fills the records' reason texts from their codes on the way in
// (aa/ground/reason_text.hpp): the firmware sends only the codes.
class SimTelemetryPort final : public hal::TelemetryPort {
 public:
  // The frames' vector is sized once: a step that sends more frames than any
  // before must not step the heap up for good (a deque's map would grow).
  explicit SimTelemetryPort(std::size_t capacity_frames = 256) : capacity_(capacity_frames) { frames_.reserve(capacity_); }
  hal::Status send(uint8_t channel, const uint8_t* data, std::size_t len) override;
  std::size_t room_frames() const override { return capacity_ - std::min(capacity_, frames_.size()); }
  std::vector<Frame>& pending() { return frames_; }
  uint64_t dropped() const { return dropped_; }

 private:
  std::size_t capacity_;
  std::vector<Frame> frames_;
  uint64_t dropped_ = 0;
};

// Frames the host delivers (LCM subscription, scenario [[command]] entries),
// queued up to capacity_frames: the board's receive queue. A frame that
// arrives while it is full is lost and counted, as the host's own losses on
// the way (add_lost) are.
class SimCommandPort final : public hal::CommandPort {
 public:
  static constexpr std::size_t kDefaultCapacityFrames = 4096;
  explicit SimCommandPort(std::size_t capacity_frames = kDefaultCapacityFrames) : capacity_(capacity_frames) {}
  void deliver(const uint8_t* data, std::size_t len);
  void add_lost(uint32_t frames);
  hal::Status receive(uint8_t* buf, std::size_t cap, std::size_t& len) override;
  uint32_t lost_frames() const override { return lost_; }
  std::size_t pending_frames() const { return frames_.size(); }

 private:
  std::size_t capacity_;
  std::deque<std::vector<uint8_t>> frames_;
  uint32_t lost_ = 0;
};

// All of the above, wired to one World, handed to the firmware as a hal::Board.
class SimBoard {
 public:
  // The tick and cycle counters start at these values (a board may boot with any).
  explicit SimBoard(sim::World& world, uint32_t start_ticks = 0, uint32_t start_cycles = 0);
  hal::Board board();

  SimNvStorage& nv() { return nv_; }
  SimTelemetryPort& telemetry() { return telemetry_; }
  SimCommandPort& commands() { return commands_; }
  SimCycleCounter& cycles() { return cycles_; }
  SimWatchdog& watchdog() { return watchdog_; }

 private:
  SimClock clock_;
  SimCycleCounter cycles_;
  SimEncoders encoders_;
  SimMotorDriver motor_;
  SimRelay relay_;
  SimRslAdc rsl_;
  SimLimitSwitches limits_;
  SimNvStorage nv_;
  SimTelemetryPort telemetry_;
  SimCommandPort commands_;
  SimWatchdog watchdog_;
  SimBrake brake_;
};

}  // namespace aa::hal_sim
