#pragma once
// A firmware configuration refusal in the scenario's terms: firmware_config_for
// derives each firmware field from scenario keys, and this names them.
#include <string>

#include "aa/fw/config_error.hpp"

namespace aa::sil {

// One line: the scenario key(s) the refused field comes from, then what the
// firmware said in the keys' units, e.g.
//   "antenna.diameter_m, link.frequency_ghz: beamwidth 0.11 deg is below the firmware's minimum 0.2 deg".
// error must not be ok().
std::string scenario_refusal(const fw::ConfigError& error);

}  // namespace aa::sil
