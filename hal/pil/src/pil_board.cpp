#include "pil_board.hpp"

#include "aa/hal/channels.hpp"

namespace aa::port::cm4 {

void LinkTx::send(hal_pil::MessageType type, uint16_t seq, const uint8_t* payload, std::size_t len) {
  const uint32_t start = timer_.count_up();
  uart_.write(frame_, hal_pil::encode(type, seq, payload, len, frame_));
  link_counts_ += timer_.count_up() - start;
}

uint32_t LinkCycleCounter::cycles() const {
  extra_ += in_.overrun_extra_us * cycles_per_us();  // modulo 2^32, as the counter
  return timer_.count_up() - tx_.link_counts() + extra_;
}

hal::Status LinkEncoders::read_counts(hal::Axis axis, int32_t& counts) {
  const std::size_t i = hal::index(axis);
  if (i >= hal::kAxisCount) return hal::Status::out_of_range;
  if (in_.encoder_status[i] != hal::Status::ok) return in_.encoder_status[i];
  counts = in_.encoder_counts[i];
  return hal::Status::ok;
}

// The same checks as every board's bridge: an unknown mode or a duty beyond
// full scale coasts the bridge.
hal::Status LinkBridge::set_output(hal::DriveMode mode, uint16_t duty_q15) {
  const bool known = mode == hal::DriveMode::coast || mode == hal::DriveMode::forward ||
                     mode == hal::DriveMode::reverse || mode == hal::DriveMode::brake;
  const bool ok = known && duty_q15 <= hal::kDutyFullQ15;
  out_.written = static_cast<uint8_t>(out_.written | hal_pil::kWroteBridge);
  out_.bridge_mode = static_cast<uint8_t>(ok ? mode : hal::DriveMode::coast);
  out_.bridge_duty_q15 = ok ? duty_q15 : 0;
  return ok ? hal::Status::ok : hal::Status::out_of_range;
}

void LinkRelay::set_energized(bool energized) {
  out_.written = static_cast<uint8_t>(out_.written | hal_pil::kWroteCoil);
  out_.coil = energized ? 1 : 0;
}

hal::Status LinkRsl::read(hal::RslSample& sample) {
  if (in_.rsl_status != hal::Status::ok) return in_.rsl_status;
  sample.code = in_.rsl_code;
  sample.seq = in_.rsl_seq;
  return hal::Status::ok;
}

void LinkBrake::set_released(bool released) {
  out_.written = static_cast<uint8_t>(out_.written | hal_pil::kWroteBrake);
  out_.brake_released = released ? 1 : 0;
}

RamNvStorage::RamNvStorage() {
  for (uint8_t& c : cells_) c = 0xFF;
}

hal::Status RamNvStorage::read(std::size_t offset, uint8_t* dst, std::size_t len) {
  if (offset > kNvBytes || len > kNvBytes - offset) return hal::Status::out_of_range;
  for (std::size_t i = 0; i < len; ++i) dst[i] = cells_[offset + i];
  return hal::Status::ok;
}

hal::Status RamNvStorage::write(std::size_t offset, const uint8_t* src, std::size_t len) {
  if (offset > kNvBytes || len > kNvBytes - offset) return hal::Status::out_of_range;
  for (std::size_t i = 0; i < len; ++i) cells_[offset + i] = src[i];
  return hal::Status::ok;
}

hal::Status LinkSerialPort::send(uint8_t channel, const uint8_t* data, std::size_t len) {
  if (len > hal::kMaxFrameBytes || channel >= hal::kChannelCount) return hal::Status::out_of_range;
  if (room_frames() == 0) return hal::Status::io_error;
  uint8_t payload[1 + hal::kMaxFrameBytes];
  payload[0] = channel;
  for (std::size_t i = 0; i < len; ++i) payload[1 + i] = data[i];
  tx_.send(hal_pil::MessageType::telemetry, seq_, payload, 1 + len);
  ++out_.telemetry_frames;
  return hal::Status::ok;
}

std::size_t LinkSerialPort::room_frames() const {
  return in_.telemetry_room > out_.telemetry_frames ? std::size_t{in_.telemetry_room} - out_.telemetry_frames : 0;
}

hal::Status LinkSerialPort::receive(uint8_t* buf, std::size_t cap, std::size_t& len) {
  if (count_ == 0) return hal::Status::no_data;
  const std::size_t slot = head_;
  head_ = (head_ + 1) % kQueueFrames;
  --count_;
  if (lens_[slot] > cap) return hal::Status::out_of_range;  // discarded
  for (std::size_t i = 0; i < lens_[slot]; ++i) buf[i] = frames_[slot][i];
  len = lens_[slot];
  return hal::Status::ok;
}

uint32_t LinkSerialPort::lost_frames() const {
  const uint32_t upstream = in_.commands_lost;
  return lost_ > UINT32_MAX - upstream ? UINT32_MAX : upstream + lost_;
}

void LinkSerialPort::deliver(const uint8_t* data, std::size_t len) {
  if (count_ == kQueueFrames || len > hal::kMaxFrameBytes) {
    ++lost_;
    return;
  }
  const std::size_t slot = (head_ + count_) % kQueueFrames;
  for (std::size_t i = 0; i < len; ++i) frames_[slot][i] = data[i];
  lens_[slot] = static_cast<uint16_t>(len);
  ++count_;
}

void PilBoard::begin(uint16_t seq, const hal_pil::Sensors& in) {
  in_ = in;
  out_ = {};
  serial_.set_request_seq(seq);
}

}  // namespace aa::port::cm4
