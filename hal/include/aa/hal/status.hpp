#pragma once
// Common vocabulary of the HAL: return codes and axis names.
#include <cstddef>
#include <cstdint>

namespace aa::hal {

// Every HAL call that can fail returns one of these (Zephyr style: a code,
// never an exception). On anything but ok, output arguments are left as they were.
enum class Status : int8_t {
  ok = 0,
  no_data = -1,       // nothing new to read (no command pending, no new RSL conversion)
  out_of_range = -2,  // an argument is outside its documented range; nothing was done
  io_error = -3,      // the device did not answer or reported a fault
};

// The positioner's two joints. q1: horizontal (M1+M2 on the conveyor),
// q2: vertical (M3). Used as an array index, so the values are fixed.
enum class Axis : uint8_t { q1 = 0, q2 = 1 };
inline constexpr std::size_t kAxisCount = 2;

constexpr std::size_t index(Axis axis) { return static_cast<std::size_t>(axis); }
// The other joint: the one the relay does not select, the one not moving.
constexpr Axis other_axis(Axis axis) { return axis == Axis::q1 ? Axis::q2 : Axis::q1; }

}  // namespace aa::hal
