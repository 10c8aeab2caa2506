// Vector table and reset handler: no C library start-up code is linked
// (-nostdlib), so this file is all that runs before main().
#include <cstddef>
#include <cstdint>
#include <utility>

#include "board.hpp"
#include "core_m4.hpp"

using Handler = void (*)();

// Symbols of the linker script cortex_m4.ld.
extern "C" {
extern uint32_t __stack_top[];
extern uint32_t __data_load[];
extern uint32_t __data_start[];
extern uint32_t __data_end[];
extern uint32_t __bss_start[];
extern uint32_t __bss_end[];
extern Handler __preinit_array_start[];
extern Handler __preinit_array_end[];
extern Handler __init_array_start[];
extern Handler __init_array_end[];

[[noreturn]] void Reset_Handler();
void Default_Handler();
// Weak: a driver that needs one of these defines it under the same name.
void NMI_Handler() __attribute__((weak, alias("Default_Handler")));
void HardFault_Handler() __attribute__((weak, alias("Default_Handler")));
void MemManage_Handler() __attribute__((weak, alias("Default_Handler")));
void BusFault_Handler() __attribute__((weak, alias("Default_Handler")));
void UsageFault_Handler() __attribute__((weak, alias("Default_Handler")));
void SVC_Handler() __attribute__((weak, alias("Default_Handler")));
void DebugMon_Handler() __attribute__((weak, alias("Default_Handler")));
void PendSV_Handler() __attribute__((weak, alias("Default_Handler")));
void SysTick_Handler();  // board.cpp
}

namespace {

// Device interrupts: the table ends at the last one an image enables. The
// board uses none yet (encoder timers count in hardware, the stub's ADC and
// serial link have no interrupt); the PIL image enables IRQ 0 (the MPS2's
// UART0 receive) only to end wfi, with interrupts masked. An interrupt past
// the table would fetch code as its vector, so a board adds every interrupt
// it enables here (an STM32F407 has 82: WWDG = 0 ... FPU = 81); each entry
// costs 4 B of flash, which the 81 unused ones of that chip took (324 B).
constexpr std::size_t kDeviceIrqCount = 1;

struct VectorTable {
  const void* initial_stack;
  Handler core[15];  // exceptions 1..15
  Handler device[kDeviceIrqCount];
};

template <std::size_t... I>
constexpr VectorTable make_vector_table(std::index_sequence<I...>) {
  return {__stack_top,
          {Reset_Handler, NMI_Handler, HardFault_Handler, MemManage_Handler, BusFault_Handler, UsageFault_Handler,
           nullptr, nullptr, nullptr, nullptr,  // reserved
           SVC_Handler, DebugMon_Handler, nullptr, PendSV_Handler, SysTick_Handler},
          {(static_cast<void>(I), Default_Handler)...}};
}

}  // namespace

// Placed at the start of flash by the linker script (VTOR resets to 0);
// constinit: a table that needed run-time initialisation would not build.
[[gnu::section(".isr_vector"), gnu::used]] constinit const VectorTable g_vector_table =
    make_vector_table(std::make_index_sequence<kDeviceIrqCount>{});

extern "C" void Reset_Handler() {
  using namespace aa::port::cm4;
  // The FPU stays off (CPACR's reset value): the image is built for the
  // soft-float ABI and has no floating point (tools/build-cortex-m4.sh).
  // .data from its load address in flash, .bss to zero. Word loops over
  // linker-aligned bounds; volatile so they are not turned into memcpy/memset
  // calls (nothing of the C library runs before its data is in place).
  volatile uint32_t* dst = __data_start;
  for (const uint32_t* src = __data_load; dst < __data_end;) *dst++ = *src++;
  for (volatile uint32_t* p = __bss_start; p < __bss_end;) *p++ = 0;

  // Static constructors, in link order (what __libc_init_array does, without
  // the _init of crti.o that -nostartfiles leaves out).
  for (Handler* f = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (Handler* f = __init_array_start; f < __init_array_end; ++f) (*f)();

  // ISO C++ does not let the program call ::main; the start-up code is the
  // implementation's, so it branches to it as crt0 does.
  __asm volatile("bl main" ::: "memory");
  safe_stop();  // main never returns; if it did, stop the motor
}

// Any exception without a handler of its own: faults, spurious interrupts.
extern "C" void Default_Handler() { aa::port::cm4::safe_stop(); }
