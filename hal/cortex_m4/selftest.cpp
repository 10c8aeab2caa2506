// Boot test of the port: fw-selftest.elf is fw.elf with this main() instead
// of main.cpp's. tools/build-cortex-m4.sh runs it on an emulated Cortex-M4
// (QEMU's mps2-an386) and it reports over Arm semihosting, so the start-up
// code, the vector table, SysTick, the board and the firmware are exercised
// on the target instruction set, not only linked:
//   - Reset_Handler copied .data, zeroed .bss and ran the static constructors
//     (after the copy);
//   - init(kDefaultFirmwareConfig) returns ok;
//   - kTicks firmware ticks run, paced by the SysTick interrupt;
//   - a go_to command written to the command mailbox (LCM command_t, as the
//     host sends it) is acknowledged as accepted with its seq, the sequencer
//     starts and the bridge is driven; a stop is acknowledged too;
//   - servo_status_t telemetry goes out at 20 Hz; no command is rejected;
//   - the stack's high-water mark (painted at start) stays below __stack_size.
// Exits through semihosting: status 0 if all passed, 1 otherwise. Semihosting
// halts a core with no debugger attached, so this image is for the emulator
// (or a debug probe) only; fw.elf has none of it.
#include <cstddef>
#include <cstdint>

#include "aa/fw/config.hpp"
#include "aa/fw/firmware.hpp"
#include "aamsg_command_t.h"
#include "board.hpp"
#include "forever.hpp"
#include "core_m4.hpp"
#include "stack_paint.hpp"

namespace {

using namespace aa;
using port::cm4::g_io;
using port::cm4::paint_stack;
using port::cm4::stack_high_water;
using port::cm4::stack_size;

constexpr uint32_t kTicks = 1000;
constexpr uint32_t kGotoTick = 100;
constexpr uint32_t kStopTick = 600;
constexpr int32_t kGotoSeq = 7;
constexpr int32_t kStopSeq = 8;

// ---- Arm semihosting (bkpt 0xAB on M-profile) ----------------------------------
constexpr uint32_t kSysWrite0 = 0x04;
constexpr uint32_t kSysExit = 0x18;
constexpr uint32_t kAdpStoppedApplicationExit = 0x20026;  // exit status 0
constexpr uint32_t kAdpStoppedRunTimeError = 0x20023;     // exit status 1

void semihost(uint32_t op, const void* arg) {
  __asm volatile("mov r0, %0\n\tmov r1, %1\n\tbkpt 0xab" : : "r"(op), "r"(arg) : "r0", "r1", "memory");
}

// A line buffer and a decimal formatter: no stdio (it would bring malloc).
class Line {
 public:
  Line& operator<<(const char* s) {
    while (*s != '\0' && len_ + 1 < sizeof buf_) buf_[len_++] = *s++;
    return *this;
  }
  struct Hex {
    uint32_t value;
  };
  Line& operator<<(Hex h) {
    *this << "0x";
    for (int shift = 28; shift >= 0; shift -= 4) {
      const auto nibble = static_cast<uint32_t>((h.value >> shift) & 0xFu);
      const char digit[2] = {static_cast<char>(nibble < 10 ? '0' + nibble : 'a' + nibble - 10), '\0'};
      *this << digit;
    }
    return *this;
  }
  Line& operator<<(int64_t v) {
    char digits[24];
    std::size_t n = 0;
    const bool negative = v < 0;
    uint64_t u = negative ? 0u - static_cast<uint64_t>(v) : static_cast<uint64_t>(v);
    do {
      digits[n++] = static_cast<char>('0' + u % 10);
      u /= 10;
    } while (u != 0);
    if (negative) *this << "-";
    while (n > 0 && len_ + 1 < sizeof buf_) buf_[len_++] = digits[--n];
    return *this;
  }
  ~Line() {
    buf_[len_++] = '\n';
    buf_[len_] = '\0';
    semihost(kSysWrite0, buf_);
  }

 private:
  char buf_[160] = {};
  std::size_t len_ = 0;
};

int g_failures = 0;

[[noreturn]] void exit_semihosting(bool passed) {
  semihost(kSysExit, reinterpret_cast<const void*>(passed ? kAdpStoppedApplicationExit : kAdpStoppedRunTimeError));
  port::cm4::safe_stop();  // not reached under an emulator or a debugger
}

void expect(bool ok, const char* what) {
  Line() << "selftest: " << (ok ? "ok   " : "FAIL ") << what;
  if (!ok) ++g_failures;
}


port::cm4::Forever<port::cm4::CortexM4Board> g_board;
port::cm4::Forever<fw::Firmware> g_firmware;

// Start-up probes: an initialised word (.data), a zero one (.bss), and a
// constructor that cannot be folded into static initialisation (it reads a
// volatile), so it runs from .init_array and sees .data already copied.
volatile uint32_t g_data_probe = 0x12345678u;
volatile uint32_t g_bss_probe;
volatile uint32_t g_ctor_probe;
struct ConstructorProbe {
  ConstructorProbe() { g_ctor_probe = g_data_probe + 1u; }
};
ConstructorProbe g_constructor_probe;

void post_command(int8_t kind, int32_t seq, int32_t q1_mdeg, int32_t q2_mdeg) {
  aamsg_command_t c{};
  c.utime = 0;
  c.seq = seq;
  c.kind = kind;
  c.q_mdeg[0] = q1_mdeg;
  c.q_mdeg[1] = q2_mdeg;
  uint8_t frame[hal::kMaxFrameBytes] = {};
  const int len = aamsg_command_t_encode(frame, 0, static_cast<int>(sizeof frame), &c);
  if (len <= 0) return;
  for (int i = 0; i < len; ++i) g_io.command_frame[i] = frame[i];
  g_io.command_len = static_cast<uint32_t>(len);  // last: the frame is complete
}

// The command_ack_t just sent on channel command_ack: seq and result, from
// its LCM encoding (8-byte type hash, utime int64, seq int32 big-endian,
// kind int8, result int8, reason string).
struct Ack {
  int32_t seq;
  int8_t result;
};
Ack last_ack() {
  uint32_t seq = 0;
  for (std::size_t i = 16; i < 20; ++i) seq = (seq << 8) | g_io.telemetry_last_frame[i];
  return {static_cast<int32_t>(seq), static_cast<int8_t>(g_io.telemetry_last_frame[21])};
}

}  // namespace

int main() {
  paint_stack();
  expect(g_data_probe == 0x12345678u && g_bss_probe == 0 && g_ctor_probe == 0x12345679u,
         "start-up: .data copied, .bss zeroed, static constructors run");
  port::cm4::CortexM4Board& board = g_board.emplace();
  fw::Firmware& firmware = g_firmware.emplace(board.hal());
  board.start();
  expect(firmware.init(fw::kDefaultFirmwareConfig).ok(), "init(kDefaultFirmwareConfig)");

  constexpr auto kAckChannel = static_cast<std::size_t>(hal::Channel::command_ack);
  constexpr auto kStatusChannel = static_cast<std::size_t>(hal::Channel::servo_status);
  Ack goto_ack{-1, -1};
  Ack stop_ack{-1, -1};
  bool moving = false;
  bool driven = false;
  uint32_t missed = 0;
  uint32_t ran = 0;
  uint32_t last = board.ticks();
  while (ran < kTicks) {
    port::cm4::disable_irq();
    if (board.ticks() == last) port::cm4::wait_for_interrupt();
    port::cm4::enable_irq();
    const uint32_t now = board.ticks();
    if (now == last) continue;
    missed += now - last - 1u;
    last = now;

    if (ran == kGotoTick) post_command(AAMSG_COMMAND_T_KIND_GOTO, kGotoSeq, 5000, -3000);
    if (ran == kStopTick) post_command(AAMSG_COMMAND_T_KIND_STOP, kStopSeq, 0, 0);
    const uint32_t acks_before = g_io.telemetry_frames[kAckChannel];
    firmware.tick();
    ++ran;
    // (The ack is the last frame unless telemetry went out later in the same
    // tick; the task table never runs both in one tick.)
    if (g_io.telemetry_frames[kAckChannel] != acks_before && g_io.telemetry_last_channel == kAckChannel) {
      (ran <= kStopTick ? goto_ack : stop_ack) = last_ack();
    }
    if (ran > kGotoTick && ran <= kStopTick) {
      moving = moving || firmware.motion() != fw::Motion::idle;
      const auto mode = static_cast<hal::DriveMode>(g_io.bridge_mode);
      driven = driven || ((mode == hal::DriveMode::forward || mode == hal::DriveMode::reverse) && g_io.bridge_duty > 0);
    }
  }

  const uint32_t status_frames = g_io.telemetry_frames[kStatusChannel];
  const uint32_t stack_used = stack_high_water();
  Line() << "selftest: ran " << int64_t{ran} << " ticks off SysTick, " << int64_t{missed} << " missed; "
         << int64_t{status_frames} << " servo_status_t frames; "
         << int64_t{g_io.telemetry_frames[kAckChannel]} << " command_ack_t frames";
  Line() << "selftest: stack high-water mark " << int64_t{stack_used} << " B of " << int64_t{stack_size()} << " B";
  expect(goto_ack.seq == kGotoSeq && goto_ack.result == 0, "go_to command acknowledged as accepted");
  expect(moving, "motion sequencer started");
  expect(driven, "bridge driven (forward/reverse, duty > 0) by the servo");
  expect(stop_ack.seq == kStopSeq && stop_ack.result == 0, "stop command acknowledged as accepted");
  expect(status_frames + 1 >= kTicks / 50 && status_frames <= kTicks / 50 + 1, "servo_status_t at 20 Hz");
  expect(firmware.commands_rejected() == 0, "no command rejected");
  expect(stack_used > 0 && stack_used < stack_size(), "stack within __stack_size");
  Line() << "selftest: " << (g_failures == 0 ? "PASS" : "FAIL");
  exit_semihosting(g_failures == 0);
}

// A fault ends the test at once, with the fault status registers, instead
// of leaving the core in safe_stop() until the emulator's timeout. (The
// configurable faults are not enabled, so they all escalate to HardFault.)
extern "C" void HardFault_Handler() {
  Line() << "selftest: FAIL HardFault, HFSR " << Line::Hex{port::cm4::reg32(port::cm4::kScbHfsr)} << " CFSR "
         << Line::Hex{port::cm4::reg32(port::cm4::kScbCfsr)} << " BFAR " << Line::Hex{port::cm4::reg32(port::cm4::kScbBfar)};
  exit_semihosting(false);
}
