#pragma once
// Test doubles for the HAL (host tests only): one fake per interface of
// hal/include/aa/hal, each recording what the firmware did to it, time
// stamped with the ticks of a FakeClock the test advances (the model is
// Pigweed's pw_digital_io mock: a fake with an event history). Inputs are
// public fields the test sets; outputs are histories of Stamped<> values.
// FakeBoard holds one of each and the hal::Board of them.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <deque>
#include <vector>

#include "aa/hal/board.hpp"
#include "aa/ground/reason_text.hpp"
#include "aa/hal/channels.hpp"

namespace aa::hal_testing {

// A value and the clock tick it was recorded at.
template <typename T>
struct Stamped {
  uint32_t tick;
  T value;
  bool operator==(const Stamped&) const = default;
};

// Time for the firmware and for the fakes' stamps: the test moves it.
class FakeClock final : public hal::TickClock {
 public:
  uint32_t ticks() const override { return now; }
  uint32_t tick_hz() const override { return hz; }
  void advance(uint32_t ticks = 1) { now += ticks; }  // wraps modulo 2^32, like the hardware counter
  uint32_t now = 0;
  uint32_t hz = 1000;
};

// A cycle counter the test sets; work "burns" time by advancing it.
class FakeCycleCounter final : public hal::CycleCounter {
 public:
  explicit FakeCycleCounter(uint32_t cycles_per_us = 1, uint32_t start = 0) : now(start), per_us(cycles_per_us) {}
  uint32_t cycles() const override { return now; }
  uint32_t cycles_per_us() const override { return per_us; }
  void advance(uint32_t cycles) { now += cycles; }  // wraps modulo 2^32, like DWT->CYCCNT
  uint32_t now;
  uint32_t per_us;
};

class FakeEncoders final : public hal::QuadratureEncoders {
 public:
  explicit FakeEncoders(const hal::TickClock& clock) : clock_(clock) {}
  hal::Status read_counts(hal::Axis axis, int32_t& out) override {
    reads.push_back({clock_.ticks(), axis});
    const std::size_t i = hal::index(axis);
    if (status[i] != hal::Status::ok) return status[i];
    out = counts[i];
    return hal::Status::ok;
  }
  int32_t counts[hal::kAxisCount] = {};
  hal::Status status[hal::kAxisCount] = {hal::Status::ok, hal::Status::ok};
  std::vector<Stamped<hal::Axis>> reads;

 private:
  const hal::TickClock& clock_;
};

// Keeps the interface's rule: a bad duty or mode is refused and coasts.
class FakeMotorDriver final : public hal::MotorDriver {
 public:
  struct Output {
    hal::DriveMode mode;
    uint16_t duty_q15;
    bool operator==(const Output&) const = default;
  };
  explicit FakeMotorDriver(const hal::TickClock& clock) : clock_(clock) {}
  hal::Status set_output(hal::DriveMode mode, uint16_t duty_q15) override {
    const bool bad = duty_q15 > hal::kDutyFullQ15 || static_cast<uint8_t>(mode) > static_cast<uint8_t>(hal::DriveMode::brake);
    outputs.push_back({clock_.ticks(), bad ? Output{hal::DriveMode::coast, 0} : Output{mode, duty_q15}});
    return bad ? hal::Status::out_of_range : hal::Status::ok;
  }
  // The bridge now (coast before the first call).
  Output output() const { return outputs.empty() ? Output{hal::DriveMode::coast, 0} : outputs.back().value; }
  std::vector<Stamped<Output>> outputs;

 private:
  const hal::TickClock& clock_;
};

// The coil's history; the contact is what the test says (no timing model).
class FakeRelay final : public hal::RelayCoil, public hal::RelayContactSense {
 public:
  explicit FakeRelay(const hal::TickClock& clock) : clock_(clock) {}
  void set_energized(bool energized) override { coil.push_back({clock_.ticks(), energized}); }
  hal::RelayContact read_contact() override { return contact; }
  bool energized() const { return !coil.empty() && coil.back().value; }
  hal::RelayContact contact = hal::RelayContact::horizontal;
  std::vector<Stamped<bool>> coil;

 private:
  const hal::TickClock& clock_;
};

class FakeRslAdc final : public hal::RslAdc {
 public:
  hal::Status read(hal::RslSample& out) override {
    if (status != hal::Status::ok) return status;
    out = sample;
    return hal::Status::ok;
  }
  hal::RslSample sample{0, 0};
  hal::Status status = hal::Status::ok;
};

class FakeLimitSwitches final : public hal::LimitSwitches {
 public:
  uint8_t read_pressed() override { return pressed; }
  uint8_t pressed = 0;  // hal::kLimit* bits
};

// Erased (0xFF) storage of size_bytes; a write can fail, or be torn after
// tear_after bytes (a power loss during it). Every write is recorded.
class FakeNvStorage final : public hal::NvStorage {
 public:
  struct Write {
    std::size_t offset;
    std::size_t len;
    bool operator==(const Write&) const = default;
  };
  explicit FakeNvStorage(const hal::TickClock& clock, std::size_t size = 256) : bytes(size, 0xFF), clock_(clock) {}
  std::size_t size_bytes() const override { return bytes.size(); }
  hal::Status read(std::size_t offset, uint8_t* dst, std::size_t len) override {
    if (offset > bytes.size() || len > bytes.size() - offset) return hal::Status::out_of_range;
    std::memcpy(dst, bytes.data() + offset, len);
    return hal::Status::ok;
  }
  hal::Status write(std::size_t offset, const uint8_t* src, std::size_t len) override {
    if (fail) return hal::Status::io_error;
    if (offset > bytes.size() || len > bytes.size() - offset) return hal::Status::out_of_range;
    writes.push_back({clock_.ticks(), {offset, len}});
    std::memcpy(bytes.data() + offset, src, std::min(len, tear_after));
    return hal::Status::ok;
  }
  std::vector<uint8_t> bytes;
  std::size_t tear_after = SIZE_MAX;
  bool fail = false;
  std::vector<Stamped<Write>> writes;

 private:
  const hal::TickClock& clock_;
};

// Frames sent, as a host board has them (the records' reason texts filled
// from their codes, aa/ground/reason_text.hpp), up to capacity_frames held (room_frames() counts down; the
// test clears frames to make room, as a link that has sent them would); a
// frame beyond that is dropped and counted, as the interface says.
class FakeTelemetryPort final : public hal::TelemetryPort {
 public:
  struct Frame {
    uint8_t channel;
    std::vector<uint8_t> bytes;
    bool operator==(const Frame&) const = default;
  };
  explicit FakeTelemetryPort(const hal::TickClock& clock, std::size_t capacity = 256) : capacity_frames(capacity), clock_(clock) {}
  hal::Status send(uint8_t channel, const uint8_t* data, std::size_t len) override {
    if (len > hal::kMaxFrameBytes || channel >= hal::kChannelCount) return hal::Status::out_of_range;
    if (frames.size() >= capacity_frames) {
      ++dropped;
      return hal::Status::io_error;
    }
    frames.push_back({clock_.ticks(), {channel, std::vector<uint8_t>(data, data + len)}});
    fw::fill_reason_text(channel, frames.back().value.bytes);
    return hal::Status::ok;
  }
  std::size_t room_frames() const override { return capacity_frames - std::min(capacity_frames, frames.size()); }
  std::size_t capacity_frames;
  std::vector<Stamped<Frame>> frames;
  uint32_t dropped = 0;

 private:
  const hal::TickClock& clock_;
};

// Frames the test queues, oldest first.
class FakeCommandPort final : public hal::CommandPort {
 public:
  hal::Status receive(uint8_t* buf, std::size_t cap, std::size_t& len) override {
    if (queued.empty()) return hal::Status::no_data;
    const std::vector<uint8_t> frame = std::move(queued.front());
    queued.pop_front();
    if (frame.size() > cap) return hal::Status::out_of_range;
    std::copy(frame.begin(), frame.end(), buf);
    len = frame.size();
    return hal::Status::ok;
  }
  uint32_t lost_frames() const override { return lost; }
  std::deque<std::vector<uint8_t>> queued;
  uint32_t lost = 0;
};

class FakeWatchdog final : public hal::Watchdog {
 public:
  explicit FakeWatchdog(const hal::TickClock& clock) : clock_(clock) {}
  void kick() override { kicks.push_back(clock_.ticks()); }
  hal::ResetCause reset_cause() const override { return cause; }
  hal::ResetCause cause = hal::ResetCause::power_on;
  std::vector<uint32_t> kicks;  // the ticks of the kicks

 private:
  const hal::TickClock& clock_;
};

class FakeBrake final : public hal::HoldingBrake {
 public:
  explicit FakeBrake(const hal::TickClock& clock) : clock_(clock) {}
  void set_released(bool is_released) override { released.push_back({clock_.ticks(), is_released}); }
  std::vector<Stamped<bool>> released;

 private:
  const hal::TickClock& clock_;
};

// One of each, stamped by clock, and the hal::Board of them.
struct FakeBoard {
  FakeBoard() = default;
  FakeBoard(const FakeBoard&) = delete;
  FakeBoard& operator=(const FakeBoard&) = delete;

  FakeClock clock;
  FakeCycleCounter cycles;
  FakeEncoders encoders{clock};
  FakeMotorDriver motor{clock};
  FakeRelay relay{clock};
  FakeRslAdc rsl;
  FakeLimitSwitches limits;
  FakeNvStorage nv{clock, 256};
  FakeTelemetryPort telemetry{clock};
  FakeCommandPort commands;
  FakeWatchdog watchdog{clock};
  FakeBrake brake{clock};
  hal::Board board{clock, cycles, encoders, motor, relay, relay, rsl, limits, nv, telemetry, commands, watchdog, brake};
};

}  // namespace aa::hal_testing
