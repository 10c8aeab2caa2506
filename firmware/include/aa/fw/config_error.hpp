#pragma once
// Why a configuration was refused: which field, why, its value and the bound
// it broke. Static strings only (no heap); the host that built the config
// knows where each field came from and says so in its own terms.
#include <cstdint>
#include <initializer_list>

namespace aa::fw {

struct ConfigError {
  const char* part = nullptr;    // the FirmwareConfig member ("align", "rsl"); set by Firmware::init
  const char* field = nullptr;   // the refused field of that part ("beamwidth_mdeg"); nullptr: accepted
  const char* reason = nullptr;  // reads after the value: "is below the firmware's minimum"
  int64_t value = 0;             // the field's value, in the field's unit
  int64_t limit = 0;             // the bound it broke, in the same unit
  bool numeric = true;           // value and limit mean something (else the reason stands alone)

  constexpr bool ok() const { return field == nullptr; }
};

// lo <= value <= hi, or the error naming the bound.
constexpr ConfigError check_range(const char* field, int64_t value, int64_t lo, int64_t hi) {
  if (value < lo) return {nullptr, field, "is below the firmware's minimum", value, lo};
  if (value > hi) return {nullptr, field, "is above the firmware's maximum", value, hi};
  return {};
}

// The error when refused (reason and limit as given), else none.
constexpr ConfigError check(bool refused, const char* field, const char* reason, int64_t value, int64_t limit) {
  return refused ? ConfigError{nullptr, field, reason, value, limit} : ConfigError{};
}

// Refused for a reason that names no bound.
constexpr ConfigError check(bool refused, const char* field, const char* reason) {
  return refused ? ConfigError{nullptr, field, reason, 0, 0, false} : ConfigError{};
}

// The first failed check, in order (all are evaluated: configurations are small).
constexpr ConfigError first_error(std::initializer_list<ConfigError> checks) {
  for (const ConfigError& e : checks) {
    if (!e.ok()) return e;
  }
  return {};
}

// The same error, attributed to a part of the firmware's configuration.
constexpr ConfigError in_part(const char* part, ConfigError e) {
  e.part = part;
  return e;
}

}  // namespace aa::fw
