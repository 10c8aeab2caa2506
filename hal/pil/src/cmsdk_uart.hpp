#pragma once
// The CMSDK APB UART (ARM DDI0479C) of the MPS2 boards, polled: the link to
// the host in the processor-in-the-loop image. UART0 at 0x40004000 is the one
// QEMU's mps2-an386 connects to its first -serial chardev.
#include <cstddef>
#include <cstdint>

#include "core_m4.hpp"

namespace aa::port::cm4 {

class CmsdkUart {
 public:
  static constexpr uintptr_t kUart0 = 0x40004000;
  explicit CmsdkUart(uintptr_t base = kUart0) : base_(base) {}

  // 8N1 at pclk / 16, the fastest divider the UART allows (QEMU's model
  // does not pace bytes by the baud rate: the link runs as fast as it can).
  // The receive interrupt is enabled but masked (PRIMASK): it only ends a
  // wfi, so the core sleeps while the host has nothing to say instead of
  // polling (under QEMU, polling competes with the I/O thread delivering
  // the bytes, and makes the link several times slower).
  void start() {
    reg32(base_ + kBauddiv) = 16;
    reg32(base_ + kCtrl) = kTxEnable | kRxEnable | kRxIntEnable;
    reg32(kNvicIser0) = 1u << kRxIrq;
  }
  void write(const uint8_t* data, std::size_t len) {
    for (std::size_t i = 0; i < len; ++i) {
      while ((reg32(base_ + kState) & kTxFull) != 0) {
      }
      reg32(base_ + kData) = data[i];
    }
  }
  // Interrupts must be masked (cpsid i): a byte arriving between the test
  // and the wfi leaves the interrupt pending, which ends the wfi at once.
  uint8_t read_blocking() {
    while ((reg32(base_ + kState) & kRxFull) == 0) wait_for_interrupt();
    const auto byte = static_cast<uint8_t>(reg32(base_ + kData) & 0xFFu);
    reg32(base_ + kIntStatus) = kRxInt;  // W1C, then the NVIC's pending bit
    reg32(kNvicIcpr0) = 1u << kRxIrq;
    return byte;
  }

 private:
  static constexpr uintptr_t kData = 0x00;
  static constexpr uintptr_t kState = 0x04;
  static constexpr uintptr_t kCtrl = 0x08;
  static constexpr uintptr_t kIntStatus = 0x0C;
  static constexpr uintptr_t kBauddiv = 0x10;
  static constexpr uint32_t kRxIntEnable = 1u << 3;
  static constexpr uint32_t kRxInt = 1u << 1;
  // UART0's receive interrupt is IRQ 0 on the MPS2 (QEMU hw/arm/mps2.c).
  static constexpr uint32_t kRxIrq = 0;
  static constexpr uintptr_t kNvicIser0 = 0xE000E100;
  static constexpr uintptr_t kNvicIcpr0 = 0xE000E280;
  static constexpr uint32_t kTxFull = 1u << 0;
  static constexpr uint32_t kRxFull = 1u << 1;
  static constexpr uint32_t kTxEnable = 1u << 0;
  static constexpr uint32_t kRxEnable = 1u << 1;
  uintptr_t base_;
};

// The CMSDK APB timer 0 of the MPS2 boards (0x40000000), free-running down
// from 2^32 - 1 at the 25 MHz peripheral clock: the image's cycle counter
// where the core has no DWT cycle counter (QEMU models none). Under
// qemu -icount shift=0 one instruction takes 1 ns of virtual time, so one
// count is 40 instructions.
class CmsdkTimer {
 public:
  static constexpr uintptr_t kTimer0 = 0x40000000;
  static constexpr uint32_t kClockHz = 25000000;
  void start() {
    reg32(kTimer0 + kCtrl) = 0;
    reg32(kTimer0 + kReload) = 0xFFFFFFFFu;
    reg32(kTimer0 + kValue) = 0xFFFFFFFFu;
    reg32(kTimer0 + kCtrl) = kEnable;
  }
  uint32_t count_up() const { return ~reg32(kTimer0 + kValue); }

 private:
  static constexpr uintptr_t kCtrl = 0x00;
  static constexpr uintptr_t kValue = 0x04;
  static constexpr uintptr_t kReload = 0x08;
  static constexpr uint32_t kEnable = 1u << 0;
};

}  // namespace aa::port::cm4
