#include "aa/hal_sim/sim_board.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "aa/ground/reason_text.hpp"
#include "aa/hal/channels.hpp"

namespace aa::hal_sim {

SimClock::SimClock(const sim::World& world, uint32_t start_ticks)
    : world_(world),
      start_ticks_(start_ticks),
      steps_per_tick_(static_cast<uint64_t>(std::llround(1.0 / (world.step_s() * kFirmwareTickHz)))) {}

uint32_t SimClock::ticks() const {
  // Modulo 2^32, as the hardware counter wraps.
  // One step per tick (the usual 1 kHz step) needs no 64-bit division.
  const uint64_t steps = world_.steps();
  return static_cast<uint32_t>(start_ticks_ + (steps_per_tick_ == 1 ? steps : steps / steps_per_tick_));
}

namespace {

int64_t steady_ns() {
  const auto ns = std::chrono::steady_clock::now().time_since_epoch();
  return std::chrono::duration_cast<std::chrono::nanoseconds>(ns).count();
}

}  // namespace

SimCycleCounter::SimCycleCounter(uint32_t start_cycles) : start_cycles_(start_cycles), start_ns_(steady_ns()) {}

int64_t SimCycleCounter::host_ns() const { return host_timed_ ? steady_ns() - start_ns_ : paused_at_ns_; }

void SimCycleCounter::set_host_timed(bool timed) {
  if (timed == host_timed_) return;
  if (timed) {
    start_ns_ = steady_ns() - paused_at_ns_;  // the pause does not count
  } else {
    paused_at_ns_ = host_ns();
  }
  host_timed_ = timed;
}

uint32_t SimCycleCounter::cycles() const {
  // Modulo 2^32, as DWT->CYCCNT wraps.
  offset_ns_ += extra_ns_;
  return static_cast<uint32_t>(start_cycles_ + static_cast<uint64_t>(host_ns()) + offset_ns_);
}

hal::Status SimEncoders::read_counts(hal::Axis axis, int32_t& counts) {
  if (hal::index(axis) >= hal::kAxisCount) return hal::Status::out_of_range;
  counts = world_.encoder_counts(axis);
  return hal::Status::ok;
}

hal::Status SimMotorDriver::set_output(hal::DriveMode mode, uint16_t duty_q15) {
  const bool known_mode = mode == hal::DriveMode::coast || mode == hal::DriveMode::forward ||
                          mode == hal::DriveMode::reverse || mode == hal::DriveMode::brake;
  if (!known_mode || duty_q15 > hal::kDutyFullQ15) {
    world_.set_driver(hal::DriveMode::coast, 0);
    return hal::Status::out_of_range;
  }
  world_.set_driver(mode, duty_q15);
  return hal::Status::ok;
}

hal::Status SimRslAdc::read(hal::RslSample& sample) {
  sample = world_.rsl_sample();
  return hal::Status::ok;
}

hal::Status SimNvStorage::read(std::size_t offset, uint8_t* dst, std::size_t len) {
  if (offset > bytes_.size() || len > bytes_.size() - offset) return hal::Status::out_of_range;
  std::copy_n(bytes_.begin() + static_cast<std::ptrdiff_t>(offset), len, dst);
  return hal::Status::ok;
}

hal::Status SimNvStorage::write(std::size_t offset, const uint8_t* src, std::size_t len) {
  if (offset > bytes_.size() || len > bytes_.size() - offset) return hal::Status::out_of_range;
  std::copy_n(src, len, bytes_.begin() + static_cast<std::ptrdiff_t>(offset));
  ++writes_;
  return hal::Status::ok;
}

hal::Status SimTelemetryPort::send(uint8_t channel, const uint8_t* data, std::size_t len) {
  if (len > hal::kMaxFrameBytes || channel >= hal::kChannelCount) return hal::Status::out_of_range;
  if (frames_.size() >= capacity_) {
    ++dropped_;
    return hal::Status::io_error;
  }
  frames_.push_back({channel, std::vector<uint8_t>(data, data + len)});
  fw::fill_reason_text(channel, frames_.back().bytes);  // the codes' texts, as the ground shows them
  return hal::Status::ok;
}

void SimCommandPort::deliver(const uint8_t* data, std::size_t len) {
  if (frames_.size() >= capacity_) {
    add_lost(1);
    return;
  }
  frames_.emplace_back(data, data + len);
}

void SimCommandPort::add_lost(uint32_t frames) { lost_ = frames > UINT32_MAX - lost_ ? UINT32_MAX : lost_ + frames; }

hal::Status SimCommandPort::receive(uint8_t* buf, std::size_t cap, std::size_t& len) {
  if (frames_.empty()) return hal::Status::no_data;
  std::vector<uint8_t> frame = std::move(frames_.front());
  frames_.pop_front();
  if (frame.size() > cap) return hal::Status::out_of_range;
  std::copy(frame.begin(), frame.end(), buf);
  len = frame.size();
  return hal::Status::ok;
}

SimBoard::SimBoard(sim::World& world, uint32_t start_ticks, uint32_t start_cycles)
    : clock_(world, start_ticks),
      cycles_(start_cycles),
      encoders_(world),
      motor_(world),
      relay_(world),
      rsl_(world),
      limits_(world),
      watchdog_(clock_),
      brake_(world) {}

hal::Board SimBoard::board() {
  return {clock_, cycles_, encoders_, motor_, relay_, relay_, rsl_, limits_, nv_, telemetry_, commands_, watchdog_, brake_};
}

}  // namespace aa::hal_sim
