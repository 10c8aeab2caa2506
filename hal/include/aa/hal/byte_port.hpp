#pragma once
#include <cstddef>
#include <cstdint>

#include "aa/hal/status.hpp"

namespace aa::hal {

// Telemetry out and commands in, as whole frames: a channel number and the
// LCM-encoded record bytes. A serial board frames them on the wire (e.g.
// COBS + CRC); the simulator publishes them on the LCM channel of that number
// unchanged. The channel numbers and names live in aa/hal/channels.hpp.
inline constexpr std::size_t kMaxFrameBytes = 256;

class TelemetryPort {
 public:
  virtual ~TelemetryPort() = default;
  // out_of_range if len > kMaxFrameBytes or the channel is unknown;
  // io_error if the link's queue is full (the frame is dropped and counted).
  virtual Status send(uint8_t channel, const uint8_t* data, std::size_t len) = 0;
  // Frames send() takes now without a drop: the firmware takes a command only
  // when its acknowledgement has room.
  virtual std::size_t room_frames() const = 0;
};

class CommandPort {
 public:
  virtual ~CommandPort() = default;
  // Copies the oldest pending command frame into buf. no_data if none;
  // out_of_range if it does not fit in cap (the frame is discarded).
  virtual Status receive(uint8_t* buf, std::size_t cap, std::size_t& len) = 0;
  // Command frames the link lost before receive() could return them (a full
  // receive queue, an overrun), since power-on; saturates.
  virtual uint32_t lost_frames() const = 0;
};

}  // namespace aa::hal
