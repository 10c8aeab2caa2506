#pragma once
// Why a configuration was refused: which field, why, its value and the bound
// it broke. Codes only (aa/fw/reasons.hpp): the texts live on the host
// (aa/ground/reason_text.hpp), which knows where each field came from and says
// so in its own terms.
#include <cstdint>
#include <type_traits>

#include "aa/fw/reasons.hpp"

namespace aa::fw {

struct ConfigError {
  ConfigPart part = ConfigPart::none;     // the FirmwareConfig member (align, rsl); set by Firmware::init
  ConfigField field = ConfigField::none;  // the refused field of that part (beamwidth_mdeg); none: accepted
  ConfigWhy reason = ConfigWhy::none;     // reads after the value: "is below the firmware's minimum"
  bool numeric = true;                    // value and limit mean something (else the reason stands alone)
  int32_t value = 0;                      // the field's value, in the field's unit (saturated to int32)
  int32_t limit = 0;                      // the bound it broke, in the same unit (saturated to int32)

  constexpr bool ok() const { return field == ConfigField::none; }
};

// A value or bound as reported, saturated to int32. Everything here stays in
// 32 bits: the Cortex-M4 build would move 64-bit arguments through VFP
// registers, and the firmware has no floating point.
template <typename T>
constexpr int32_t reported(T x) {
  static_assert(sizeof(T) <= 4, "fields and bounds are 32-bit");
  if constexpr (std::is_unsigned_v<T> && sizeof(T) == 4) {
    return x > static_cast<T>(INT32_MAX) ? INT32_MAX : static_cast<int32_t>(x);
  } else {
    return static_cast<int32_t>(x);
  }
}

// lo <= value <= hi (compared in the field's type), or the error naming the bound.
template <typename T>
constexpr ConfigError check_range(ConfigField field, T value, std::type_identity_t<T> lo, std::type_identity_t<T> hi) {
  if (value < lo) return {ConfigPart::none, field, ConfigWhy::below_minimum, true, reported(value), reported(lo)};
  if (value > hi) return {ConfigPart::none, field, ConfigWhy::above_maximum, true, reported(value), reported(hi)};
  return {};
}

// The error when refused (reason and limit as given), else none.
template <typename V, typename L>
constexpr ConfigError check(bool refused, ConfigField field, ConfigWhy reason, V value, L limit) {
  return refused ? ConfigError{ConfigPart::none, field, reason, true, reported(value), reported(limit)} : ConfigError{};
}

// Refused for a reason that names no bound.
constexpr ConfigError check(bool refused, ConfigField field, ConfigWhy reason) {
  return refused ? ConfigError{ConfigPart::none, field, reason, false, 0, 0} : ConfigError{};
}

// A configuration's rules judged in order, keeping the first refusal: the
// rules after it are not judged (their arguments still are computed, so
// keep them safe for any input: divisions guarded). Each rule is one call
// out of line, so a check_config() costs the image a call per rule rather
// than a stored ConfigError each (issue 13's flash budget).
class ConfigCheck {
 public:
  // lo <= value <= hi, compared in the field's type.
  template <typename T>
  ConfigCheck& range(ConfigField field, T value, std::type_identity_t<T> lo, std::type_identity_t<T> hi) {
    static_assert(sizeof(T) <= 4, "fields and bounds are 32-bit");
    if constexpr (std::is_signed_v<T>) {
      return range_signed(field, value, lo, hi);
    } else {
      return range_unsigned(field, value, lo, hi);
    }
  }
  // Refused when `refused`, for the reason and with the limit given.
  template <typename V, typename L>
  ConfigCheck& refuse_if(bool refused, ConfigField field, ConfigWhy reason, V value, L limit) {
    return refuse_numeric(refused, field, reason, reported(value), reported(limit));
  }
  // Refused for a reason that names no bound.
  ConfigCheck& refuse_if(bool refused, ConfigField field, ConfigWhy reason);
  const ConfigError& error() const { return error_; }

 private:
  ConfigCheck& range_signed(ConfigField field, int32_t value, int32_t lo, int32_t hi);
  ConfigCheck& range_unsigned(ConfigField field, uint32_t value, uint32_t lo, uint32_t hi);
  ConfigCheck& refuse_numeric(bool refused, ConfigField field, ConfigWhy reason, int32_t value, int32_t limit);
  ConfigError error_{};
};

// The same error, attributed to a part of the firmware's configuration.
constexpr ConfigError in_part(ConfigPart part, ConfigError e) {
  e.part = part;
  return e;
}

}  // namespace aa::fw
