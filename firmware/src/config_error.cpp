#include "aa/fw/config_error.hpp"

namespace aa::fw {

ConfigCheck& ConfigCheck::range_signed(ConfigField field, int32_t value, int32_t lo, int32_t hi) {
  if (error_.ok()) error_ = check_range(field, value, lo, hi);
  return *this;
}

ConfigCheck& ConfigCheck::range_unsigned(ConfigField field, uint32_t value, uint32_t lo, uint32_t hi) {
  if (error_.ok()) error_ = check_range(field, value, lo, hi);
  return *this;
}

ConfigCheck& ConfigCheck::refuse_numeric(bool refused, ConfigField field, ConfigWhy reason, int32_t value, int32_t limit) {
  if (error_.ok()) error_ = check(refused, field, reason, value, limit);
  return *this;
}

ConfigCheck& ConfigCheck::refuse_if(bool refused, ConfigField field, ConfigWhy reason) {
  if (error_.ok()) error_ = check(refused, field, reason);
  return *this;
}

}  // namespace aa::fw
