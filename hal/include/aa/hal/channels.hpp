#pragma once
#include <cstdint>

namespace aa::hal {

// Channel numbers on the byte ports and the LCM channel each maps to on the host.
// The payload on each channel is the LCM encoding of the named aamsg type.
enum class Channel : uint8_t {
  command = 0,      // aamsg.command_t, host -> firmware
  command_ack = 1,  // aamsg.command_ack_t, firmware -> host
  servo_status = 2, // aamsg.servo_status_t, firmware -> host
  align_status = 3, // aamsg.align_status_t, firmware -> host
  align_event = 4,  // aamsg.align_event_t, firmware -> host
  fault_status = 5, // aamsg.fault_status_t, firmware -> host
  fault_event = 6,  // aamsg.fault_event_t, firmware -> host
};
inline constexpr uint8_t kChannelCount = 7;

constexpr const char* lcm_channel_name(Channel channel) {
  switch (channel) {
    case Channel::command: return "AA_COMMAND";
    case Channel::command_ack: return "AA_COMMAND_ACK";
    case Channel::servo_status: return "AA_SERVO";
    case Channel::align_status: return "AA_ALIGN";
    case Channel::align_event: return "AA_ALIGN_EVENT";
    case Channel::fault_status: return "AA_FAULT";
    case Channel::fault_event: return "AA_FAULT_EVENT";
  }
  return nullptr;
}

}  // namespace aa::hal
