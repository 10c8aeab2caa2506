#pragma once
#include <cstdint>

namespace aa::hal {

// Why the processor last came out of reset (RCC->CSR on an STM32: PORRSTF,
// BORRSTF, IWDGRSTF, SFTRSTF), read once at start-up.
enum class ResetCause : uint8_t {
  power_on = 0,  // first power-up
  brownout = 1,  // the supply dipped below the brown-out threshold (or was lost) and came back
  watchdog = 2,  // the watchdog was not kicked in time
  software = 3,  // a requested reset
};

// Independent watchdog: resets the processor unless kick() is called at least
// once per timeout (a few tens of ticks). Once started it cannot be stopped.
class Watchdog {
 public:
  virtual ~Watchdog() = default;
  virtual void kick() = 0;
  virtual ResetCause reset_cause() const = 0;
};

}  // namespace aa::hal
