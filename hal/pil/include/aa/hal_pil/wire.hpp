#pragma once
// The processor-in-the-loop link: the messages the host (the simulated plant)
// and the Cortex-M4 image exchange over one UART, and their framing. Shared,
// byte for byte, by both ends; freestanding C++ (no host headers), so the
// image compiles it with the firmware's flags. docs/pil.md has the tables.
//
// A message on the wire, every multi-byte field little-endian:
//   sync   2  0xA5 0x5A
//   type   1  MessageType
//   seq    2  the host's request number; a reply echoes it
//   len    2  payload bytes, 0 .. kMaxPayloadBytes
//   payload len
//   crc    4  CRC-32 (IEEE 802.3: poly 0x04C11DB7 reflected, init and final
//            xor 0xFFFFFFFF) over type, seq, len and payload
// A reader that loses sync (a bad CRC, a length out of range) hunts for the
// next sync pair; every such loss is counted.
#include <cstddef>
#include <cstdint>

#include "aa/hal/relay.hpp"
#include "aa/hal/status.hpp"
#include "aa/hal/watchdog.hpp"

namespace aa::hal_pil {

inline constexpr uint8_t kSync0 = 0xA5;
inline constexpr uint8_t kSync1 = 0x5A;
inline constexpr std::size_t kHeaderBytes = 7;   // sync, type, seq, len
inline constexpr std::size_t kCrcBytes = 4;
inline constexpr std::size_t kMaxPayloadBytes = 1024;  // the configuration is the largest
inline constexpr std::size_t kMaxMessageBytes = kHeaderBytes + kMaxPayloadBytes + kCrcBytes;

enum class MessageType : uint8_t {
  // Host to image.
  config = 0x01,   // payload: the FirmwareConfig's bytes (same layout on both ABIs, size checked)
  reset = 0x02,    // payload: Sensors. A cold start of the firmware with that reset cause, then init()
  tick = 0x03,     // payload: Sensors, count (1), then per command frame for the image's
                   // receive queue: len (2), its LCM bytes. One firmware tick
  // Image to host.
  telemetry = 0x81,  // payload: channel (1), the frame's LCM bytes; sent while the tick runs
  actuators = 0x82,  // payload: Actuators (+ the init() result after a reset): the end of a request
  refused = 0x83,    // payload: RefusalReason (1): a request the image could not take
  config_ok = 0x84,  // payload: none: the configuration is stored
  // Both ways: the host asks (no payload), the image answers with its
  // stack's high-water mark (4) and the stack's size (4), bytes.
  status = 0x05,
};
// One request is in flight at a time, so a refusal of a bad frame answers
// the request that was sent last.

enum class RefusalReason : uint8_t { bad_frame = 1, config_size = 2, no_config = 3, unknown_type = 4 };

uint32_t crc32(const uint8_t* data, std::size_t len, uint32_t crc = 0);

// Bounded little-endian writer and reader; a reader past the end reads zeros
// and remembers it (ok() false).
class Writer {
 public:
  Writer(uint8_t* buf, std::size_t cap) : buf_(buf), cap_(cap) {}
  void u8(uint8_t v);
  void u16(uint16_t v);
  void u32(uint32_t v);
  void i32(int32_t v) { u32(static_cast<uint32_t>(v)); }
  void bytes(const uint8_t* src, std::size_t len);
  std::size_t size() const { return len_; }
  bool ok() const { return ok_; }

 private:
  uint8_t* buf_;
  std::size_t cap_;
  std::size_t len_ = 0;
  bool ok_ = true;
};

class Reader {
 public:
  Reader(const uint8_t* buf, std::size_t len) : buf_(buf), len_(len) {}
  uint8_t u8();
  uint16_t u16();
  uint32_t u32();
  int32_t i32() { return static_cast<int32_t>(u32()); }
  std::size_t remaining() const { return len_ - pos_; }
  const uint8_t* here() const { return buf_ + pos_; }
  bool ok() const { return ok_; }

 private:
  const uint8_t* buf_;
  std::size_t len_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

// What the board's inputs read this tick: the host samples them from the
// plant once, before the tick, as the SIL board would at each HAL call (the
// world does not change within a tick).
struct Sensors {
  uint32_t ticks = 0;                       // TickClock::ticks()
  int32_t encoder_counts[2] = {0, 0};       // QuadratureEncoders, q1 and q2
  hal::Status encoder_status[2] = {hal::Status::ok, hal::Status::ok};
  uint16_t rsl_code = 0;                    // RslAdc: the sample and the read's status
  uint32_t rsl_seq = 0;
  hal::Status rsl_status = hal::Status::ok;
  hal::RelayContact relay_contact = hal::RelayContact::horizontal;
  uint8_t limits_pressed = 0;               // LimitSwitches, hal::kLimit* bits
  uint32_t commands_lost = 0;               // CommandPort::lost_frames() upstream of the image (the host's queue)
  uint16_t telemetry_room = 0;              // TelemetryPort::room_frames() on the host before the tick
  uint32_t overrun_extra_us = 0;            // fault injection: each cycle-counter read adds this (as SimCycleCounter)
  hal::ResetCause reset_cause = hal::ResetCause::power_on;  // Watchdog::reset_cause(): sent in full requests only
};

// The Sensors on the wire: a byte of these bits, then only the groups that
// differ from the previous request the image took (ticks: when not one more);
// a full request (every reset, and every request after a lost one) has them
// all, and the reset cause. At rest a tick request carries no field at all.
inline constexpr uint8_t kHasTicks = 1u << 0;          // ticks (4)
inline constexpr uint8_t kHasEncoders = 1u << 1;       // counts (4 + 4), status (1 + 1)
inline constexpr uint8_t kHasRsl = 1u << 2;            // code (2), seq (4), status (1)
inline constexpr uint8_t kHasSwitches = 1u << 3;       // relay contact (1), limit switches (1)
inline constexpr uint8_t kHasCommandsLost = 1u << 4;   // (4)
inline constexpr uint8_t kHasTelemetryRoom = 1u << 5;  // (2)
inline constexpr uint8_t kHasOverrun = 1u << 6;        // (4)
inline constexpr uint8_t kSensorsFull = 1u << 7;       // all of the above and the reset cause (1)
// A request's flag, not a field: "answer with every Actuators group" (after
// a lost reply the host's copy may be stale). Carried in a full request's
// byte: every request after a loss is full.
inline constexpr uint8_t kSensorsFullReply = kSensorsFull;
inline constexpr std::size_t kFullSensorsBytes = 35;

// What the firmware did during a request. On the wire: a byte of these
// bits, then the groups present: the outputs it wrote (the host applies only
// those, with the last value written), the telemetry count when not 0, the
// link status, the probe and the counter rate when they changed since the
// last reply (or all in a full reply), then the tasks that ran.
inline constexpr uint8_t kWroteBridge = 1u << 0;         // bridge mode (1), duty (2)
inline constexpr uint8_t kWroteCoil = 1u << 1;           // coil (1)
inline constexpr uint8_t kWroteBrake = 1u << 2;          // brake released (1)
inline constexpr uint8_t kKickedWatchdog = 1u << 3;      // no field
inline constexpr uint8_t kHasTelemetryFrames = 1u << 4;  // (2)
inline constexpr uint8_t kHasLinkStatus = 1u << 5;       // command slots free (1), rx errors (4), commands lost (4)
inline constexpr uint8_t kHasProbe = 1u << 6;            // Probe (14)
inline constexpr uint8_t kHasCyclesPerUs = 1u << 7;      // (4)

// Bits of Probe::flags.
inline constexpr uint8_t kProbeBeyondMount = 1u << 0;
inline constexpr uint8_t kProbeFade = 1u << 1;
inline constexpr uint8_t kProbeWantsDrive = 1u << 2;   // << axis
inline constexpr uint8_t kProbeInPosition = 1u << 4;   // << axis
inline constexpr uint8_t kProbeRelookPending = 1u << 6;  // a spoiled probe waits to be looked at again

// The firmware state the host's judge reads (what a debugger would watch):
// the alignment mode and flags, the servos' targets and states.
struct Probe {
  int8_t align_mode = 0;          // fw::AlignMode
  uint8_t flags = 0;              // kProbe*
  int32_t target_raw[2] = {0, 0};  // servo targets, Q16.16 deg
  uint32_t alignments = 0;
};

inline constexpr std::size_t kTaskSlots = 4;
// The image's receive queue of command frames (the host fills it up to its room).
inline constexpr std::size_t kCommandQueueFrames = 8;

struct Actuators {
  uint8_t written = 0;                      // kWrote* and kKickedWatchdog
  uint8_t bridge_mode = 0;                  // hal::DriveMode
  uint16_t bridge_duty_q15 = 0;
  uint8_t coil = 0;
  uint8_t brake_released = 0;
  uint8_t command_slots_free = 0;           // the image's receive queue
  uint16_t telemetry_frames = 0;            // telemetry messages sent during this request
  uint32_t rx_errors = 0;                   // messages the image dropped (bad CRC, sync lost), since boot
  uint32_t commands_lost = 0;               // CommandPort::lost_frames() as the firmware sees it
  Probe probe;
  uint8_t tasks_ran = 0;                    // bit per scheduler task that ran in this tick
  uint32_t task_cycles[kTaskSlots] = {};    // their work, in the image's cycle counter's units (on the wire: only theirs)
  uint32_t cycles_per_us = 0;
};
// The shortest reply: the bits and the tasks-ran byte.
inline constexpr std::size_t kMinActuatorsBytes = 2;

// flags: kSensorsFull (every group), which also asks for a full reply.
void put(Writer& w, const Sensors& s, const Sensors& before, uint8_t flags);
Sensors get_sensors(Reader& r, const Sensors& before, uint8_t& flags);
void put(Writer& w, const Actuators& a, const Actuators& before, bool full);
// Groups not present keep before's values; outputs not written are 0.
Actuators get_actuators(Reader& r, const Actuators& before);

// Writes one whole message into out (kMaxMessageBytes); returns its size.
std::size_t encode(MessageType type, uint16_t seq, const uint8_t* payload, std::size_t len, uint8_t* out);

// Reassembles messages from a byte stream.
class FrameReader {
 public:
  struct Message {
    MessageType type;
    uint16_t seq;
    const uint8_t* payload;
    std::size_t len;
  };
  // Feeds one byte; true when it completed a message with a good CRC
  // (message() is valid until the next push).
  bool push(uint8_t byte);
  const Message& message() const { return message_; }
  // Messages lost: a bad CRC or a length beyond kMaxPayloadBytes.
  uint32_t errors() const { return errors_; }

 private:
  enum class State : uint8_t { sync0, sync1, header, body };
  State state_ = State::sync0;
  uint8_t buf_[kMaxMessageBytes] = {};
  std::size_t have_ = 0;
  std::size_t need_ = 0;
  uint32_t errors_ = 0;
  Message message_{};
};

}  // namespace aa::hal_pil
