// Arbitrary text into the scenario loader: parse_scenario() and validate()
// may only throw aa::sim::ScenarioError (one line naming the source). A
// scenario that passes both is run as aa-sim would run it, for a few ticks:
// the World, the firmware on its board, and the scenario's commands.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "aa/sil/config_refusal.hpp"
#include "aa/sil/firmware_host.hpp"
#include "aa/sim/scenario.hpp"
#include "aa/sim/world.hpp"

namespace {

constexpr int kSteps = 20;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  aa::sim::ScenarioConfig config;
  try {
    config = aa::sim::parse_scenario(text, "fuzz.toml");
    aa::sim::validate(config);
  } catch (const aa::sim::ScenarioError& error) {
    // The documented one-line message, naming the source.
    const std::string what = error.what();
    if (what.rfind("fuzz.toml", 0) != 0 || what.find('\n') != std::string::npos) __builtin_trap();
    return 0;
  }
  // Anything else escaping (std::invalid_argument from a plant model, say)
  // reaches libFuzzer as an uncaught exception: a finding.
  aa::sim::World world(config);
  aa::sil::FirmwareHost host(world, aa::sil::firmware_config_for(config));
  if (!host.ok()) {
    // A configuration the firmware cannot serve (a plan below the reading's
    // range, say) is refused as aa-sim refuses it: one line naming the
    // scenario keys and the reason.
    const std::string refusal = aa::sil::scenario_refusal(host.init_error());
    if (refusal.find('.') == std::string::npos || refusal.find(':') == std::string::npos ||
        refusal.find('\n') != std::string::npos) {
      __builtin_trap();
    }
    return 0;
  }
  for (int i = 0; i < kSteps; ++i) {
    host.step();
  }
  return 0;
}
