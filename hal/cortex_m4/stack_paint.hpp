#pragma once
// The main stack's high-water mark by painting: fill the unused stack with a
// pattern at start, later find the lowest word that is no longer the pattern.
// Used by the boot test (selftest.cpp) and the PIL image (pil_main.cpp).
#include <cstdint>

extern "C" uint32_t __stack_limit[];  // cortex_m4.ld
extern "C" uint32_t __stack_top[];

namespace aa::port::cm4 {

inline constexpr uint32_t kStackPaint = 0x5AA5C33Cu;

inline uint32_t stack_size() {
  return static_cast<uint32_t>(reinterpret_cast<uintptr_t>(__stack_top) - reinterpret_cast<uintptr_t>(__stack_limit));
}

inline uint32_t stack_pointer() {
  uint32_t sp = 0;
  __asm volatile("mov %0, sp" : "=r"(sp));
  return sp;
}

// Fills the unused stack below the current frame with kStackPaint.
inline void paint_stack() {
  volatile uint32_t* p = __stack_limit;
  volatile uint32_t* const end = reinterpret_cast<volatile uint32_t*>(stack_pointer() - 64);
  while (p < end) *p++ = kStackPaint;
}

// Bytes of stack ever used: from the top down to the lowest overwritten word.
inline uint32_t stack_high_water() {
  const volatile uint32_t* p = __stack_limit;
  while (*p == kStackPaint) ++p;
  return static_cast<uint32_t>(reinterpret_cast<uintptr_t>(__stack_top) - reinterpret_cast<uintptr_t>(p));
}

}  // namespace aa::port::cm4
