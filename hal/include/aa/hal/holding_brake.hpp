#pragma once

namespace aa::hal {

// The spring-applied (power-off) holding brake on the motor shafts: engaged
// unless its coil is powered, so a lost supply or a processor in reset (the
// release output floats) always brakes. The firmware releases it to move.
class HoldingBrake {
 public:
  virtual ~HoldingBrake() = default;
  virtual void set_released(bool released) = 0;
};

}  // namespace aa::hal
