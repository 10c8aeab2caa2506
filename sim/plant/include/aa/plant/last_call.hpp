#pragma once
// The last result of a pure function of doubles, kept with the bit patterns
// of its arguments: called again with the same bits (the mount at rest, a
// steady base, no rain), it returns that result without calling the function,
// so it is bit for bit what the call would give. Bits, not ==: -0.0 == 0.0,
// yet a function may tell them apart.
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>

namespace aa::plant {

template <std::size_t N, typename Result>
class LastCall {
 public:
  // f() computes the result for args (it is called only when they changed).
  template <typename F>
  const Result& operator()(const std::array<double, N>& args, F&& f) {
    std::array<uint64_t, N> bits{};
    for (std::size_t i = 0; i < N; ++i) bits[i] = std::bit_cast<uint64_t>(args[i]);
    if (!valid_ || bits != bits_) {
      result_ = f();
      bits_ = bits;
      valid_ = true;
    }
    return result_;
  }

 private:
  bool valid_ = false;
  std::array<uint64_t, N> bits_{};
  Result result_{};
};

}  // namespace aa::plant
