#pragma once
// The few architectural Cortex-M4 core registers the port touches (ARMv7-M
// Architecture Reference Manual, B3.2 System Control Space, B3.3 SysTick,
// C1.8 DWT). They sit at the same addresses on every Cortex-M4, whatever the
// vendor; device peripherals are in board.hpp.
#include <cstdint>

namespace aa::port::cm4 {

inline volatile uint32_t& reg32(uintptr_t address) { return *reinterpret_cast<volatile uint32_t*>(address); }

// SysTick: 24-bit down counter, interrupt on reaching zero.
inline constexpr uintptr_t kSysTickCtrl = 0xE000E010;  // SYST_CSR
inline constexpr uintptr_t kSysTickLoad = 0xE000E014;  // SYST_RVR
inline constexpr uintptr_t kSysTickVal = 0xE000E018;   // SYST_CVR
inline constexpr uint32_t kSysTickEnable = 1u << 0;
inline constexpr uint32_t kSysTickInterrupt = 1u << 1;
inline constexpr uint32_t kSysTickCoreClock = 1u << 2;  // count the processor clock, not the external reference
inline constexpr uint32_t kSysTickMaxReload = 0x00FFFFFF;

// System control block.
inline constexpr uintptr_t kScbShpr3 = 0xE000ED20;  // priorities of PendSV [23:16] and SysTick [31:24]
inline constexpr uintptr_t kScbCfsr = 0xE000ED28;  // configurable fault status (MemManage, BusFault, UsageFault)
inline constexpr uintptr_t kScbHfsr = 0xE000ED2C;  // HardFault status
inline constexpr uintptr_t kScbBfar = 0xE000ED38;  // BusFault address

// Debug exception and monitor control: TRCENA powers the DWT.
inline constexpr uintptr_t kDemcr = 0xE000EDFC;
inline constexpr uint32_t kDemcrTrcena = 1u << 24;

// Data watchpoint and trace unit: the free-running cycle counter.
inline constexpr uintptr_t kDwtCtrl = 0xE0001000;
inline constexpr uintptr_t kDwtCyccnt = 0xE0001004;
inline constexpr uint32_t kDwtCyccntEna = 1u << 0;
inline constexpr uint32_t kDwtNoCyccnt = 1u << 25;  // read-only: the part has no cycle counter

inline void disable_irq() { __asm volatile("cpsid i" ::: "memory"); }
inline void enable_irq() { __asm volatile("cpsie i" ::: "memory"); }
inline void wait_for_interrupt() { __asm volatile("wfi" ::: "memory"); }

}  // namespace aa::port::cm4
