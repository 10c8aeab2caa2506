// The Cortex-M4 image: the board, the firmware, and a loop that runs one
// firmware tick per SysTick tick and sleeps in between.
#include <cstdint>

#include "aa/fw/config.hpp"
#include "aa/fw/firmware.hpp"
#include "board.hpp"
#include "forever.hpp"
#include "core_m4.hpp"

namespace {


aa::port::cm4::Forever<aa::port::cm4::CortexM4Board> g_board;
aa::port::cm4::Forever<aa::fw::Firmware> g_firmware;

// Ticks the loop could not keep up with (tick() took longer than a tick);
// for a debugger. The firmware's own measure is servo_status_t.tick_work_max_us.
volatile uint32_t g_ticks_missed;

}  // namespace

int main() {
  using namespace aa::port::cm4;
  CortexM4Board& board = g_board.emplace();
  aa::fw::Firmware& firmware = g_firmware.emplace(board.hal());
  board.start();
  if (!firmware.init(aa::fw::kDefaultFirmwareConfig).ok()) safe_stop();

  uint32_t last = board.ticks();
  for (;;) {
    // Sleep until SysTick has advanced. Interrupts are masked around the test
    // so a tick landing between it and wfi still wakes the core (a pending
    // interrupt ends wfi even while masked; it is taken after cpsie).
    disable_irq();
    if (board.ticks() == last) wait_for_interrupt();
    enable_irq();
    const uint32_t now = board.ticks();
    if (now == last) continue;
    // One tick() per pass, never a burst to catch up: the servo's sample
    // period stays 1 ms and a late tick is counted, not replayed.
    g_ticks_missed = g_ticks_missed + (now - last - 1u);
    last = now;
    firmware.tick();
  }
}
