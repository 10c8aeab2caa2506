#pragma once
// A scenario: every parameter of the simulated world, plus the timed events,
// open-loop drive entries and operator commands that happen in it.
// Loaded from TOML (see keys.hpp for every key, its unit, range and meaning).
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "aa/plant/antenna.hpp"
#include "aa/plant/encoder.hpp"
#include "aa/plant/link.hpp"
#include "aa/plant/motor.hpp"
#include "aa/plant/relay.hpp"
#include "aa/plant/rsl_sensor.hpp"

namespace aa::sim {

// A scenario file that cannot be used. what() is one line naming the file,
// line and key, e.g. "storm.toml:12: link.distance_km: -2 is below the minimum 0.01 [km]".
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The seeds a scenario, --seed and aa-bench take: 0 .. 9e15, exact in a double.
inline constexpr uint64_t kMaxSeed = 9'000'000'000'000'000;

struct SimParams {
  double duration_s = 60.0;     // simulated time to run
  double step_s = 0.001;        // plant integration step (the firmware tick is 1 ms)
  uint64_t seed = 1;            // seeds every random process (noise, gusts)
  double telemetry_hz = 50.0;   // plant-truth publication rate on LCM and in the log
};

struct MountParams {
  double q1_init_deg = 0.0;     // joint angles at start (the link was aligned at q = 0)
  double q2_init_deg = 0.0;
  double soft_limit_deg = 44.0; // the firmware's soft limits (installer setting); the truth times excursions past them
  plant::TravelLimits travel;   // limit switches and hard stops, both axes
};

enum class EventKind { slip, drift, wind, rain, power_loss, fault, far_slip };

// [[event]] kind = "fault": what fails (docs/faults.md), and how.
enum class FaultType { stall, encoder, limit_switch, relay, rsl_sensor, brownout, overrun };
enum class FaultMode { none, frozen, jump, reversed, welded, open, stuck, rail, silent, slow, hang };

// The names scenario files use.
const char* fault_type_name(FaultType type);
const char* fault_mode_name(FaultMode mode);

// One [[event]]. Only the fields of its kind are meaningful.
struct Event {
  EventKind kind = EventKind::slip;
  double t_s = 0.0;                 // start time
  double az_deg = 0.0;              // slip: step rotation of the base about the vertical; far_slip: of the far dish
  double el_deg = 0.0;              // slip, far_slip: step rotation about the horizontal
  double az_dps = 0.0;              // drift: rotation rates of the base
  double el_dps = 0.0;
  double duration_s = 0.0;          // drift, wind, rain, power_loss: how long it lasts
  double amplitude_deg = 0.0;       // wind: sway amplitude of the sinusoid
  double frequency_hz = 0.0;        // wind: sway frequency (tower/mast mode)
  double direction_deg = 0.0;       // wind: sway direction, 0 = pure az, 90 = pure el
  double gust_amplitude_deg = 0.0;  // wind: peak extra deflection of one gust
  double gust_rate_per_min = 0.0;   // wind: mean gust arrivals (Poisson)
  double gust_duration_s = 4.0;     // wind: length of one gust (raised cosine)
  double rate_mm_h = 0.0;           // rain: rain rate at the plateau
  double ramp_s = 0.0;              // rain: rise and fall time of the rate
  FaultType fault = FaultType::stall;  // fault: what fails (for duration_s)
  FaultMode mode = FaultMode::none;    // fault: how (encoder, relay, rsl_sensor, overrun)
  int axis = 0;                     // fault: 0 q1 (az), 1 q2 (el) for stall, encoder, limit_switch
  double work_us = 1500.0;          // fault overrun, slow: extra work per cycle-counter read
  int line = 0;                     // source line, for error messages
};

enum class DriveAxis { az, el };

// One [[drive]] entry (open-loop mode, bypasses any firmware): from t_s on the
// relay selects `axis` and the driver holds `volts` on it.
struct DriveEntry {
  double t_s = 0.0;
  DriveAxis axis = DriveAxis::az;
  double volts = 0.0;
  int line = 0;
};

enum class CommandKind { go_to, jog, stop, set_gains, clear_fault, get_param, set_param, commission };

// One [[command]] entry: an operator command sent to the firmware at t_s, as
// it would arrive over LCM. Values are not range-checked here: judging them
// is the firmware's job (it acknowledges with a reason).
struct CommandEntry {
  CommandKind kind = CommandKind::stop;
  double t_s = 0.0;
  double q1_deg = 0.0;        // goto; commission: the bearing's az
  double q2_deg = 0.0;        // goto; commission: the bearing's el
  double radius_deg = 0.0;    // commission: the search's half-width per axis
  int axis = 0;               // jog, set_gains: 0 q1 (az), 1 q2 (el)
  double delta_deg = 0.0;     // jog
  double kp_v_per_deg = 0.0;  // set_gains
  double ti_s = 0.0;          // set_gains, 0: no integral action
  double td_s = 0.0;          // set_gains, 0: no derivative action
  int param_id = -1;          // get_param, set_param: the firmware parameter `key` names (docs/parameters.md)
  double value = 0.0;         // set_param: in the parameter's unit (an integer)
  int line = 0;
};

// Where a scalar key's value came from, for messages that involve several
// keys: "file.toml:12", "--set key=value" or "--duration 5".
struct KeyOrigin {
  std::string key;
  std::string where;
  int64_t order;  // later is larger: a file key's line; options (after the file) above every line
};

struct ScenarioConfig {
  std::string source = "<built-in default>";  // file name, for messages
  SimParams sim;
  plant::LinkParams link;  // includes our antenna (link.local_antenna) and the far end's
  plant::RslSensorParams rsl;
  double supply_v = 7.2;
  plant::MotorParams motor_h = plant::horizontal_defaults();
  plant::MotorParams motor_v = plant::vertical_defaults();
  plant::EncoderParams encoder_h;
  plant::EncoderParams encoder_v;
  plant::RelayParams relay;
  MountParams mount;
  std::vector<Event> events;
  std::vector<DriveEntry> drives;
  std::vector<CommandEntry> commands;
  std::vector<KeyOrigin> assigned;  // every scalar key set by the file or an override, in order
};

// The scenario that runs when aa-sim is given no file (scenarios/default.toml,
// embedded at build time).
const char* default_scenario_toml();

// Parses TOML text into a config, starting from the defaults. Throws ScenarioError.
ScenarioConfig parse_scenario(const std::string& toml_text, const std::string& source_name);
// Reads and parses a file; a file that cannot be opened or read to its end
// is a ScenarioError too. The source name is the path made printable.
ScenarioConfig load_scenario_file(const std::string& path);

// Applies one `--set key=value` override; the value is read as a TOML value
// (a bare word is taken as a string). Throws ScenarioError.
void apply_override(ScenarioConfig& config, const std::string& assignment);
// Sets one key from a value's text, checked as in a scenario file; errors
// name `origin` (an option such as "--duration 5"). Throws ScenarioError.
void apply_value(ScenarioConfig& config, const std::string& key, const std::string& text, const std::string& origin);

// Where the key set last among keys came from ("file.toml:12", "--set ..."),
// or the scenario's name when all of them kept their defaults.
std::string where_set_last(const ScenarioConfig& config, const std::vector<std::string>& keys);

// Checks what depends on several keys (event times against the duration,
// the step against the firmware tick, the mount's limits and start angles).
// The message starts with where the key that breaks it was set (of two keys,
// the one set last) and names the other key, its value and where it came from.
// Throws ScenarioError.
void validate(const ScenarioConfig& config);

}  // namespace aa::sim
