#include "aa/gw/metrics.hpp"

#include <array>
#include <chrono>
#include <cstdio>
#include <string_view>

namespace aa::gw {
namespace {

constexpr std::array<const char*, 8> kModeNames{"monitor", "verify", "peak", "acquire", "hold", "manual", "fault", "parked"};
constexpr std::array<const char*, 8> kFaultNames{"stall", "encoder", "limit", "relay", "rsl_sensor", "brownout", "overrun", "watchdog"};
constexpr std::array<const char*, 2> kJointNames{"q1", "q2"};
// servo_status_t.PARAMS_* by value (docs/parameters.md).
constexpr std::array<const char*, 6> kParamStoreNames{"blank", "loaded", "corrupt", "other_version", "write_failed", "refused"};

std::string number(double value) {
  char text[40];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}
std::string number(int64_t value) { return std::to_string(value); }
std::string number(uint64_t value) { return std::to_string(value); }
std::string number(int32_t value) { return std::to_string(value); }
std::string cdb(int64_t centi) { return number(static_cast<double>(centi) / 100.0); }
std::string milli(int64_t thousandths) { return number(static_cast<double>(thousandths) / 1000.0); }

class Exposition {
 public:
  // HELP starts with the unit in brackets, as the .lcm files write it.
  void family(std::string_view name, std::string_view type, std::string_view unit, std::string_view help) {
    text_ += "# HELP ";
    text_ += name;
    text_ += " [";
    text_ += unit;
    text_ += "] ";
    text_ += help;
    text_ += "\n# TYPE ";
    text_ += name;
    text_ += ' ';
    text_ += type;
    text_ += '\n';
  }
  void sample(std::string_view name, std::string_view labels, const std::string& value) {
    text_ += name;
    if (!labels.empty()) {
      text_ += '{';
      text_ += labels;
      text_ += '}';
    }
    text_ += ' ';
    text_ += value;
    text_ += '\n';
  }
  std::string take() { return std::move(text_); }

 private:
  std::string text_;
};

const char* interval_name(const PmBin& bin) { return bin.interval_s() == 15 * 60 ? "15min" : "24h"; }

std::string label(std::string_view key, std::string_view value) {
  return std::string(key) + "=\"" + std::string(value) + "\"";
}

void g826_families(Exposition& out, const G826Tracker& g826) {
  struct Counter {
    const char* name;
    const char* unit;
    const char* help;
    int64_t G826Counts::*field;
  };
  const std::array<Counter, 4> counters{{
      {"es_seconds", "s", "errored seconds (ITU-T G.826 ES, RFC 8561 es)", &G826Counts::es},
      {"ses_seconds", "s", "severely errored seconds (ITU-T G.826 SES, RFC 8561 ses)", &G826Counts::ses},
      {"bbe_blocks", "count", "background block errors (ITU-T G.826 BBE, RFC 8561 bbe)", &G826Counts::bbe},
      {"uas_seconds", "s", "unavailable seconds (ITU-T G.826 UAS, RFC 8561 uas)", &G826Counts::uas},
  }};
  for (const Counter& c : counters) {
    const std::string total = std::string("aa_error_performance_") + c.name + "_total";
    out.family(total, "counter", c.unit, std::string("simulated link: ") + c.help + " since the simulator run began");
    if (g826.total()) out.sample(total, "", number((*g826.total()).*c.field));
  }
  for (const Counter& c : counters) {
    const std::string name = std::string("aa_error_performance_interval_") + c.name;
    out.family(name, "gauge", c.unit,
               std::string("simulated link: ") + c.help +
                   " in the current and the previous UTC-aligned 15-minute and 24-hour interval");
    for (const PmBin* bin : {&g826.bin_15min(), &g826.bin_24h()}) {
      if (!bin->started()) continue;
      const std::string interval = label("interval", interval_name(*bin));
      out.sample(name, interval + "," + label("bin", "current"), number(bin->current().*c.field));
      if (bin->previous()) out.sample(name, interval + "," + label("bin", "previous"), number((*bin->previous()).*c.field));
    }
  }
  out.family("aa_error_performance_interval_start_timestamp_seconds", "gauge", "s",
             "start of the current G.826 interval, since the Unix epoch (UTC)");
  for (const PmBin* bin : {&g826.bin_15min(), &g826.bin_24h()}) {
    if (!bin->started()) continue;
    out.sample("aa_error_performance_interval_start_timestamp_seconds", label("interval", interval_name(*bin)),
               number(bin->current_start_s()));
  }
}

void level_families(Exposition& out, const MountView& mount) {
  const aamsg::align_status_t* align = mount.align.message ? &*mount.align.message : nullptr;
  const aamsg::link_quality_t* link = mount.link.message ? &*mount.link.message : nullptr;
  out.family("aa_actual_received_level_dbm", "gauge", "dBm",
             "received signal level (RFC 8561 actual-received-level): source=\"firmware\" the filtered reading the "
             "firmware works with, source=\"simulator_truth\" the true level, mean over the last second (simulator only)");
  if (align) out.sample("aa_actual_received_level_dbm", label("source", "firmware"), cdb(align->rsl_cdbm));
  if (link) out.sample("aa_actual_received_level_dbm", label("source", "simulator_truth"), number(link->rsl_dbm));
  if (!align) return;
  out.family("aa_reference_received_level_dbm", "gauge", "dBm",
             "reference level the alignment works to (measured on the peak, or the link plan's)");
  out.sample("aa_reference_received_level_dbm", "", cdb(align->rsl_expected_cdbm));
  out.family("aa_received_level_alarm_threshold_dbm", "gauge", "dBm",
             "level below which the alarm is raised (RFC 8561 received-level-alarm-threshold)");
  out.sample("aa_received_level_alarm_threshold_dbm", "", cdb(int64_t{align->rsl_expected_cdbm} - align->alarm_margin_cdb));
  out.family("aa_received_level_alarm", "gauge", "bool", "1 while the received-level alarm is raised (a sustained drop)");
  out.sample("aa_received_level_alarm", "", number(int32_t{align->alarm}));
  out.family("aa_received_level_below_range", "gauge", "bool",
             "1 while the reading sits at the bottom of the ODU's range: the level is lower, by how much unknown");
  out.sample("aa_received_level_below_range", "", number(int32_t{align->rsl_below_range}));
  out.family("aa_alignment_mode", "gauge", "bool", "alignment supervisor mode: 1 for the mode it is in, 0 for the others");
  for (std::size_t m = 0; m < kModeNames.size(); ++m) {
    out.sample("aa_alignment_mode", label("mode", kModeNames[m]), align->mode == static_cast<int>(m) ? "1" : "0");
  }
}

void servo_families(Exposition& out, const MountView& mount) {
  if (!mount.servo.message) return;
  const aamsg::servo_status_t& servo = *mount.servo.message;
  out.family("aa_joint_angle_degrees", "gauge", "deg",
             "joint angle from the encoder (q1 horizontal = rotctld azimuth, q2 vertical = elevation)");
  for (std::size_t j = 0; j < 2; ++j) out.sample("aa_joint_angle_degrees", label("joint", kJointNames[j]), milli(servo.position_mdeg[j]));
  out.family("aa_joint_target_degrees", "gauge", "deg", "commanded joint target");
  for (std::size_t j = 0; j < 2; ++j) out.sample("aa_joint_target_degrees", label("joint", kJointNames[j]), milli(servo.target_mdeg[j]));
  out.family("aa_relay_driver_axis", "gauge", "bool", "1 for the joint the SPDT relay routes the motor driver to");
  for (std::size_t j = 0; j < 2; ++j) {
    out.sample("aa_relay_driver_axis", label("joint", kJointNames[j]), servo.relay_axis == static_cast<int>(j) ? "1" : "0");
  }
  out.family("aa_relay_state", "gauge", "enum", "relay state machine state (docs/relay_switch.md)");
  out.sample("aa_relay_state", "", number(int32_t{servo.relay_state}));
  out.family("aa_relay_fault_code", "gauge", "enum", "relay fault code, 0 none (docs/relay_switch.md)");
  out.sample("aa_relay_fault_code", "", number(int32_t{servo.relay_fault}));
  out.family("aa_relay_operations_total", "counter", "count", "relay coil transfers since the firmware booted");
  out.sample("aa_relay_operations_total", "", number(servo.relay_switches));
  out.family("aa_commands_rejected_total", "counter", "count", "commands the firmware rejected since it booted");
  out.sample("aa_commands_rejected_total", "", number(servo.commands_rejected));
  out.family("aa_param_store", "gauge", "bool",
             "1 for what the firmware's parameter store held at boot or its last write (docs/parameters.md)");
  for (std::size_t k = 0; k < kParamStoreNames.size(); ++k) {
    out.sample("aa_param_store", label("state", kParamStoreNames[k]), servo.param_store == static_cast<int>(k) ? "1" : "0");
  }
}

void fault_families(Exposition& out, const MountView& mount) {
  if (!mount.fault.message) return;
  const aamsg::fault_status_t& fault = *mount.fault.message;
  out.family("aa_faults_total", "counter", "count", "faults raised since the firmware booted, by kind (docs/faults.md)");
  for (std::size_t k = 0; k < kFaultNames.size(); ++k) out.sample("aa_faults_total", label("kind", kFaultNames[k]), number(fault.raised[k]));
  out.family("aa_fault_active", "gauge", "bool", "1 while a fault of this kind is active (latched ones until CLEAR_FAULT)");
  for (std::size_t k = 0; k < kFaultNames.size(); ++k) {
    out.sample("aa_fault_active", label("kind", kFaultNames[k]), ((fault.active_mask >> k) & 1) != 0 ? "1" : "0");
  }
}

void gateway_families(Exposition& out, const MountView& mount, const GatewayStats& stats, SteadyClock::time_point now) {
  out.family("aa_realignments_total", "counter", "count", "alignments ended since the gateway started, by outcome");
  for (std::size_t o = 0; o < kRealignOutcomes; ++o) {
    out.sample("aa_realignments_total", label("outcome", outcome_name(static_cast<RealignOutcome>(o))), number(mount.realignments[o]));
  }
  out.family("aa_commands_sent_total", "counter", "count", "commands the gateway sent on AA_COMMAND");
  out.sample("aa_commands_sent_total", "", number(mount.commands_sent));
  out.family("aa_commands_dropped_total", "counter", "count",
             "commands the gateway sent that got no AA_COMMAND_ACK within the timeout");
  out.sample("aa_commands_dropped_total", "", number(mount.commands_dropped));
  out.family("aa_rotctld_clients", "gauge", "count", "rotctld clients connected now");
  out.sample("aa_rotctld_clients", "", number(int32_t{stats.rotctld_clients}));
  out.family("aa_telemetry_age_seconds", "gauge", "s", "time since the last message on each telemetry channel");
  const auto age = [&](const char* channel, bool have, SteadyClock::time_point at) {
    if (!have) return;
    out.sample("aa_telemetry_age_seconds", label("channel", channel),
               number(std::chrono::duration<double>(now - at).count()));
  };
  age("AA_SERVO", mount.servo.message.has_value(), mount.servo.at);
  age("AA_ALIGN", mount.align.message.has_value(), mount.align.at);
  age("AA_FAULT", mount.fault.message.has_value(), mount.fault.at);
  age("AA_LINK_QUALITY", mount.link.message.has_value(), mount.link.at);
}

}  // namespace

std::string render_metrics(MountView& mount, const GatewayStats& stats, SteadyClock::time_point now, int64_t unix_s) {
  mount.g826.roll(unix_s);
  Exposition out;
  level_families(out, mount);
  servo_families(out, mount);
  fault_families(out, mount);
  g826_families(out, mount.g826);
  gateway_families(out, mount, stats, now);
  return out.take();
}

}  // namespace aa::gw
