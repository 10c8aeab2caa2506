// The processor-in-the-loop image (fw-pil.elf): the firmware on PilBoard,
// served by the host over UART0 (docs/pil.md). Every request from the host
// is answered: a tick or a reset with the outputs (preceded by the telemetry
// it sent), a bad or unknown message with a refusal. Nothing runs between
// requests: the host owns time, as in the software-in-the-loop run.
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "aa/fw/config.hpp"
#include "aa/fw/firmware.hpp"
#include "aa/hal_pil/probe.hpp"
#include "aa/hal_pil/wire.hpp"
#include "cmsdk_uart.hpp"
#include "forever.hpp"
#include "pil_board.hpp"
#include "stack_paint.hpp"

namespace {

using aa::hal_pil::MessageType;
using aa::hal_pil::RefusalReason;
using aa::port::cm4::PilBoard;

// The host sends the FirmwareConfig as bytes: both ABIs lay it out alike
// (fixed-width members only), and its size is checked against this image's.
static_assert(std::is_trivially_copyable_v<aa::fw::FirmwareConfig>);

aa::port::cm4::CmsdkUart g_uart;
aa::port::cm4::Forever<PilBoard> g_board;
aa::port::cm4::Forever<aa::fw::Firmware> g_firmware;
aa::port::cm4::Forever<aa::hal_pil::FrameReader> g_reader;
aa::fw::FirmwareConfig g_config;
uint8_t g_reply[aa::hal_pil::kMaxPayloadBytes];
aa::hal_pil::Actuators g_last_reply;  // what the host holds: the groups the next reply may leave out

void refuse(PilBoard& board, uint16_t seq, RefusalReason reason) {
  const auto r = static_cast<uint8_t>(reason);
  board.tx().send(MessageType::refused, seq, &r, 1);
}

// Appends the ConfigError of a reset's init(): ok, numeric, value, limit,
// then the part, field and reason codes (aa/fw/reasons.hpp, one byte each).
void put_init_result(aa::hal_pil::Writer& w, const aa::fw::ConfigError& e) {
  w.u8(e.ok() ? 1 : 0);
  w.u8(e.numeric ? 1 : 0);
  w.i32(e.value);
  w.i32(e.limit);
  w.u8(static_cast<uint8_t>(e.part));
  w.u8(static_cast<uint8_t>(e.field));
  w.u8(static_cast<uint8_t>(e.reason));
}

// The request's outputs, the firmware's state and, per task that ran in
// this tick, its work.
void reply(PilBoard& board, uint16_t seq, bool full, uint32_t rx_errors, const aa::fw::Firmware& firmware,
           const uint32_t* runs_before, const aa::fw::ConfigError* init) {
  aa::hal_pil::Actuators& out = board.outputs();
  out.command_slots_free = static_cast<uint8_t>(board.serial().free_frames());
  out.rx_errors = rx_errors;
  out.commands_lost = board.serial().lost_frames();
  out.probe = aa::hal_pil::probe_of(firmware);
  out.cycles_per_us = board.hal().cycles.cycles_per_us();
  const auto& stats = firmware.scheduler().stats();
  for (std::size_t i = 0; i < stats.size() && i < aa::hal_pil::kTaskSlots; ++i) {
    if (runs_before == nullptr || stats[i].runs == runs_before[i]) continue;
    out.tasks_ran = static_cast<uint8_t>(out.tasks_ran | (1u << i));
    out.task_cycles[i] = stats[i].last_cycles;
  }
  aa::hal_pil::Writer w(g_reply, sizeof g_reply);
  aa::hal_pil::put(w, out, g_last_reply, full);
  g_last_reply = out;
  if (init != nullptr) put_init_result(w, *init);
  board.tx().send(MessageType::actuators, seq, g_reply, w.size());
}

// Queues the command frames a tick request carries.
void deliver_commands(PilBoard& board, aa::hal_pil::Reader& r) {
  const uint8_t count = r.u8();
  for (uint8_t i = 0; i < count && r.ok(); ++i) {
    const std::size_t len = r.u16();
    if (len > r.remaining()) {
      board.serial().count_lost();
      return;
    }
    board.serial().deliver(r.here(), len);
    for (std::size_t k = 0; k < len; ++k) (void)r.u8();
  }
}

}  // namespace

int main() {
  using namespace aa::port::cm4;
  paint_stack();
  disable_irq();  // nothing runs from interrupts here: the UART's only ends wfi
  g_uart.start();
  PilBoard& board = g_board.emplace(g_uart);
  board.start();
  aa::hal_pil::FrameReader& reader = g_reader.emplace();
  bool have_config = false;
  aa::fw::Firmware* firmware = nullptr;
  uint32_t errors_seen = 0;
  uint16_t last_seq = 0;
  for (;;) {
    if (!reader.push(g_uart.read_blocking())) {
      if (reader.errors() != errors_seen) {
        errors_seen = reader.errors();
        refuse(board, last_seq, RefusalReason::bad_frame);
      }
      continue;
    }
    const aa::hal_pil::FrameReader::Message& m = reader.message();
    last_seq = m.seq;
    aa::hal_pil::Reader r(m.payload, m.len);
    switch (m.type) {
      case MessageType::config:
        if (m.len != sizeof g_config) {
          refuse(board, m.seq, RefusalReason::config_size);
          break;
        }
        std::memcpy(&g_config, m.payload, sizeof g_config);
        have_config = true;
        board.tx().send(MessageType::config_ok, m.seq, nullptr, 0);
        break;
      case MessageType::reset: {
        if (!have_config) {
          refuse(board, m.seq, RefusalReason::no_config);
          break;
        }
        uint8_t flags = 0;
        board.begin(m.seq, aa::hal_pil::get_sensors(r, board.inputs(), flags));
        // A cold start: a new firmware object over the old one (never
        // destroyed: nothing it owns outlives it), board and NV kept.
        firmware = &g_firmware.emplace(board.hal());
        const aa::fw::ConfigError init = firmware->init(g_config);
        reply(board, m.seq, true, reader.errors(), *firmware, nullptr, &init);
        break;
      }
      case MessageType::tick: {
        if (firmware == nullptr) {
          refuse(board, m.seq, RefusalReason::no_config);
          break;
        }
        uint8_t flags = 0;
        board.begin(m.seq, aa::hal_pil::get_sensors(r, board.inputs(), flags));
        deliver_commands(board, r);
        uint32_t runs_before[aa::hal_pil::kTaskSlots] = {};
        const auto& stats = firmware->scheduler().stats();
        for (std::size_t i = 0; i < stats.size() && i < aa::hal_pil::kTaskSlots; ++i) runs_before[i] = stats[i].runs;
        firmware->tick();
        reply(board, m.seq, (flags & aa::hal_pil::kSensorsFullReply) != 0, reader.errors(), *firmware, runs_before, nullptr);
        break;
      }
      case MessageType::status: {
        uint8_t payload[8];
        aa::hal_pil::Writer w(payload, sizeof payload);
        w.u32(stack_high_water());
        w.u32(stack_size());
        board.tx().send(MessageType::status, m.seq, payload, w.size());
        break;
      }
      default:
        refuse(board, m.seq, RefusalReason::unknown_type);
        break;
    }
  }
}
