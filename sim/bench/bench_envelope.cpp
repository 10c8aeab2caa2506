#include "bench_envelope.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "aa/plant/antenna.hpp"
#include "aa/plant/link.hpp"
#include "aa/plant/motor.hpp"
#include "aa/sil/alignment_metrics.hpp"
#include "aa/sil/firmware_host.hpp"
#include "aa/sil/settled_stop.hpp"
#include "aa/sim/keys.hpp"
#include "aa/sim/scenario.hpp"
#include "aa/sim/world.hpp"

namespace aa::bench {
namespace {

constexpr double kDisturbAtS = 12.0;  // after the firmware has stored its commissioned position (10 s at plan)
// A run ends early once the supervisor, having triggered after the
// disturbance, has rested (monitor, parked, fault) this long with the events
// over; the reproducing command carries the time it ended.
constexpr double kSettledS = 10.0;
constexpr double kPeakReadings = 600.0;  // readings a slow reading's peak may need (after_s below)
constexpr double kFarEndPeakDb = 0.5; // far_end: "ended on its own peak" = our pointing loss at most this
constexpr double kInBudgetScanDps = 3.0;  // gross: a 30 deg blind search fits its budget at this scan speed or more
constexpr double kEfficiency = 0.6;   // both dishes (the keys' default)

using Rng = std::mt19937_64;

double uniform(Rng& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
double log_uniform(Rng& rng, double lo, double hi) { return std::exp(uniform(rng, std::log(lo), std::log(hi))); }
int uniform_int(Rng& rng, int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); }

// splitmix64: run i of class c gets a seed of its own from (base, c, i); it
// seeds both the draws and the world (sim.seed, below 2^52 to stay in the key's range).
uint64_t run_seed(uint64_t base, int klass, int index) {
  uint64_t z = base + 0x9e3779b97f4a7c15ULL * (static_cast<uint64_t>(klass) * 1000003ULL + static_cast<uint64_t>(index) + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return (z ^ (z >> 31)) & ((1ULL << 52) - 1);
}

// Interpolation in a frequency table: log f against log y (P.838 k, gases) or y (P.838 alpha).
double interpolate(const std::vector<std::pair<double, double>>& table, double f_ghz, bool log_y) {
  const auto hi = std::lower_bound(table.begin(), table.end(), f_ghz, [](const auto& row, double f) { return row.first < f; });
  if (hi == table.begin()) return hi->second;
  if (hi == table.end()) return table.back().second;
  const auto lo = hi - 1;
  const double s = (std::log(f_ghz) - std::log(lo->first)) / (std::log(hi->first) - std::log(lo->first));
  return log_y ? std::exp(std::log(lo->second) + s * (std::log(hi->second) - std::log(lo->second)))
               : lo->second + s * (hi->second - lo->second);
}

// ITU-R P.838-3 table 5 (horizontal polarization): f [GHz], k_H, alpha_H.
// Log-log interpolation of k and lin-log of alpha, as the recommendation does
// (at 38.5 GHz: 0.4098, 0.8780 against the tabulated 0.4108, 0.8779).
const std::vector<std::pair<double, double>> kRainK = {
    {6, 0.0007056}, {7, 0.001915}, {8, 0.004115}, {10, 0.01217}, {12, 0.02386}, {15, 0.04481}, {20, 0.09164},
    {25, 0.1571}, {30, 0.2403}, {35, 0.3374}, {40, 0.4431}, {50, 0.6600}, {60, 0.8606}, {70, 1.0315},
    {80, 1.1704}, {90, 1.2807}};
const std::vector<std::pair<double, double>> kRainAlpha = {
    {6, 1.5900}, {7, 1.4810}, {8, 1.3905}, {10, 1.2571}, {12, 1.1825}, {15, 1.1233}, {20, 1.0568},
    {25, 0.9991}, {30, 0.9485}, {35, 0.9047}, {40, 0.8673}, {50, 0.8084}, {60, 0.7656}, {70, 0.7345},
    {80, 0.7115}, {90, 0.6944}};
// Gaseous absorption, dB/km, sea level, 7.5 g/m^3 water vapour (ITU-R P.676
// figure, read off to about 20 %): the 22 GHz water line and the 60 GHz oxygen band.
const std::vector<std::pair<double, double>> kGasDbPerKm = {
    {6, 0.008}, {10, 0.012}, {15, 0.04}, {18, 0.08}, {22, 0.2}, {26, 0.14}, {30, 0.1}, {38, 0.12}, {45, 0.2},
    {50, 0.45}, {54, 3.0}, {57, 11.0}, {60, 15.0}, {63, 11.0}, {66, 2.0}, {70, 0.45}, {80, 0.35}, {90, 0.4}};

// Receiver thresholds by modulation (BER 1e-6, 28 MHz class): QPSK .. 256QAM.
const std::vector<std::pair<const char*, double>> kModulations = {
    {"QPSK", -85.0}, {"16QAM", -80.0}, {"64QAM", -75.0}, {"256QAM", -70.0}};

// The reading's draws, one line each: key, log-uniform?, lo, hi. A key that
// this aa-sim does not list (--list-keys) is left out, with a note.
struct ReadingDraw {
  const char* key;
  bool log_scale;
  double lo;
  double hi;
};
const std::vector<ReadingDraw> kReadingDraws = {
    {"rsl.update_hz", true, 1.0, 100.0},
    {"rsl.noise_db_rms", false, 0.0, 1.5},
    {"rsl.resolution_db", true, 0.01, 1.0},
    {"rsl.offset_db", false, -5.0, 5.0},
    {"rsl.slope_error_pct", false, -10.0, 10.0},
};

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

struct Hop {
  double frequency_ghz;
  double diameter_m;
  int taper_p;
  double far_diameter_m;
  int far_taper_p;
  double distance_km;
  const char* modulation;
  double threshold_dbm;
  double margin_db;  // nominal RSL above the threshold
  double tx_power_dbm;
  double hpbw_deg;
  double far_hpbw_deg;
  double rain_k;
  double rain_alpha;
  double gas_db_per_km;
};

// The hop: frequency log-uniform 6-86 GHz; dishes 0.2-1.8 m and tapers 0-2 at
// each end, ours redrawn until its HPBW is 0.2-6 deg; length log-uniform
// 0.5-30 km; the threshold from a modulation draw; the nominal RSL 25-55 dB
// above it and at most -27 dBm (the reading's -20 dBm top, less a +5 dB
// offset and 2 dB of noise); the tx power that gives it, redrawn unless
// 0-30 dBm (an ODU's range).
Hop draw_hop(Rng& rng) {
  for (;;) {
    Hop h{};
    h.frequency_ghz = log_uniform(rng, 6.0, 86.0);
    h.diameter_m = uniform(rng, 0.2, 1.8);
    h.taper_p = uniform_int(rng, 0, 2);
    h.far_diameter_m = uniform(rng, 0.2, 1.8);
    h.far_taper_p = uniform_int(rng, 0, 2);
    h.distance_km = log_uniform(rng, 0.5, 30.0);
    const auto& mod = kModulations[static_cast<std::size_t>(uniform_int(rng, 0, static_cast<int>(kModulations.size()) - 1))];
    h.modulation = mod.first;
    h.threshold_dbm = mod.second;
    h.margin_db = uniform(rng, 25.0, std::min(55.0, -27.0 - h.threshold_dbm));
    try {
      const plant::AntennaPattern ours({h.diameter_m, kEfficiency, h.taper_p, -10.0}, h.frequency_ghz * 1e9);
      const plant::AntennaPattern far({h.far_diameter_m, kEfficiency, h.far_taper_p, -10.0}, h.frequency_ghz * 1e9);
      h.hpbw_deg = ours.hpbw_deg();
      h.far_hpbw_deg = far.hpbw_deg();
    } catch (const std::invalid_argument&) {
      continue;  // a dish too small for the wavelength
    }
    if (h.hpbw_deg < 0.2 || h.hpbw_deg > 6.0) continue;
    h.rain_k = interpolate(kRainK, h.frequency_ghz, true);
    h.rain_alpha = interpolate(kRainAlpha, h.frequency_ghz, false);
    h.gas_db_per_km = interpolate(kGasDbPerKm, h.frequency_ghz, true);
    plant::LinkParams p;
    p.frequency_ghz = h.frequency_ghz;
    p.distance_km = h.distance_km;
    p.tx_power_dbm = 0.0;
    p.local_antenna = {h.diameter_m, kEfficiency, h.taper_p, -10.0};
    p.remote_antenna = {h.far_diameter_m, kEfficiency, h.far_taper_p, -10.0};
    p.gas_loss_db_per_km = h.gas_db_per_km;
    h.tx_power_dbm = h.threshold_dbm + h.margin_db - plant::LinkBudget(p).nominal_rsl_dbm();
    if (h.tx_power_dbm < 0.0 || h.tx_power_dbm > 30.0) continue;
    return h;
  }
}

struct ClassSpec {
  const char* name;
  const char* rule;  // success rule, printed in the header
};
const std::vector<ClassSpec> kClasses = {
    {"in_lobe", "slip 0.25-1 HPBW: realigned (within 1 dB and staying, in monitor), not on a sidelobe, not harmed"},
    {"near", "slip 1-4 HPBW: as in_lobe"},
    {"gross", "slip 4 HPBW-30 deg: in budget (scan >= 3 deg/s) as in_lobe; out of budget: as in_lobe, or parked, not harmed"},
    {"rain", "rain cell 10-150 mm/h, fade slope 0.2-5 dB/s or a step: not harmed and no blind search (acquire)"},
    {"far_end", "far dish turned 0.25-2 far HPBW: not harmed, no blind search, our pointing loss <= 0.5 dB at the end"},
    {"wind", "sway + gusts up to 0.5 HPBW: not harmed and no blind search"},
    {"power_loss", "slip 0.5-2 HPBW, power lost 2.5-6 s later for 0.5-5 s: as in_lobe"},
};

// One run, drawn: the aa-sim keys (--set) and the events (TOML), which make
// the scenario both here and on the reproducing command line.
struct Draw {
  int klass = 0;
  int index = 0;
  uint64_t seed = 0;
  Hop hop{};
  double update_hz = 0.0;
  std::vector<std::string> sets;
  std::string events_toml;
  double end_of_events_s = kDisturbAtS;
  double duration_s = 0.0;
};

std::string event_toml(const std::string& kind, const std::vector<std::pair<std::string, double>>& fields) {
  std::string s = "[[event]]\nkind = \"" + kind + "\"\n";
  for (const auto& [k, v] : fields) s += k + " = " + number_text(v) + "\n";
  return s;
}

std::pair<double, double> direction_split(Rng& rng, double magnitude_deg) {
  const double phi = uniform(rng, 0.0, 2.0 * std::numbers::pi);
  return {magnitude_deg * std::cos(phi), magnitude_deg * std::sin(phi)};
}

Draw draw_run(uint64_t base_seed, int klass, int index, const std::vector<ReadingDraw>& readings, double search_budget_s) {
  Draw d;
  d.klass = klass;
  d.index = index;
  d.seed = run_seed(base_seed, klass, index);
  Rng rng(d.seed);
  d.hop = draw_hop(rng);
  const Hop& h = d.hop;
  const auto set = [&d](const std::string& key, double v) { d.sets.push_back(key + "=" + number_text(v)); };
  d.sets.push_back("sim.seed=" + std::to_string(d.seed));  // exact: %.6g would round it
  set("link.frequency_ghz", h.frequency_ghz);
  set("link.distance_km", h.distance_km);
  set("link.tx_power_dbm", h.tx_power_dbm);
  set("link.rx_threshold_dbm", h.threshold_dbm);
  set("link.gas_loss_db_per_km", h.gas_db_per_km);
  set("link.rain_k_h", h.rain_k);
  set("link.rain_alpha_h", h.rain_alpha);
  set("link.far_diameter_m", h.far_diameter_m);
  set("link.far_taper_p", h.far_taper_p);
  set("antenna.diameter_m", h.diameter_m);
  set("antenna.taper_p", h.taper_p);
  for (const ReadingDraw& r : readings) {
    const double v = r.log_scale ? log_uniform(rng, r.lo, r.hi) : uniform(rng, r.lo, r.hi);
    set(r.key, v);
    if (std::string(r.key) == "rsl.update_hz") d.update_hz = std::stod(number_text(v));
  }
  const double t0 = kDisturbAtS;
  const std::string name = kClasses[static_cast<std::size_t>(klass)].name;
  const auto slip = [&](double magnitude_deg) {
    const auto [az, el] = direction_split(rng, magnitude_deg);
    d.events_toml += event_toml("slip", {{"t_s", t0}, {"az_deg", az}, {"el_deg", el}});
  };
  // Simulated time after the disturbance, at most. A peak needs about as
  // many readings at any rate (its sweeps, dwells and probes are counted in
  // readings), so a classes' window holds kPeakReadings update periods on
  // top of its seconds: 600 s more at 1 Hz, 6 s at 100 Hz (the probes after
  // a rain cell or a wind likewise). The time goals
  // (in-lobe median 4 s) are those of readings at 30 Hz or faster.
  const double peak_window_s = kPeakReadings / d.update_hz;
  double after_s = 60.0 + peak_window_s;
  if (name == "in_lobe") {
    slip(uniform(rng, 0.25, 1.0) * h.hpbw_deg);
  } else if (name == "near") {
    slip(uniform(rng, 1.0, 4.0) * h.hpbw_deg);
    after_s = 180.0 + peak_window_s;
  } else if (name == "gross") {
    slip(uniform(rng, 4.0 * h.hpbw_deg, 30.0));
    after_s = search_budget_s + 120.0;  // room to park after the budget
  } else if (name == "rain") {
    // The plateau's loss over the hop, P.838 with the hop's coefficients.
    const double rate = uniform(rng, 10.0, 150.0);
    const double loss_db = h.rain_k * std::pow(rate, h.rain_alpha) * h.distance_km;
    // A quarter of the cells arrive as a step; the rest at a fade slope
    // log-uniform 0.2-5 dB/s, raised where needed to keep the ramp <= 300 s.
    const bool step = uniform(rng, 0.0, 1.0) < 0.25;
    const double slope = std::max(log_uniform(rng, 0.2, 5.0), loss_db / 300.0);
    const double ramp_s = step ? 0.0 : loss_db / slope;
    const double duration_s = 2.0 * ramp_s + uniform(rng, 10.0, 40.0);
    d.events_toml += event_toml("rain", {{"t_s", t0}, {"rate_mm_h", rate}, {"duration_s", duration_s}, {"ramp_s", ramp_s}});
    d.end_of_events_s = t0 + duration_s;
    after_s = duration_s + 60.0 + peak_window_s;  // a probe after the cell needs readings too
  } else if (name == "far_end") {
    const auto [az, el] = direction_split(rng, uniform(rng, 0.25, 2.0) * h.far_hpbw_deg);
    d.events_toml += event_toml("far_slip", {{"t_s", t0}, {"az_deg", az}, {"el_deg", el}});
  } else if (name == "wind") {
    const double sway = uniform(rng, 0.05, 0.35) * h.hpbw_deg;
    const double gust = uniform(rng, 0.0, 0.5 * h.hpbw_deg - sway);  // sway + gust <= 0.5 HPBW
    const double duration_s = uniform(rng, 60.0, 120.0);
    d.events_toml += event_toml("wind", {{"t_s", t0}, {"amplitude_deg", sway}, {"frequency_hz", uniform(rng, 0.2, 2.0)},
                                         {"direction_deg", uniform(rng, -180.0, 180.0)}, {"gust_amplitude_deg", gust},
                                         {"gust_rate_per_min", uniform(rng, 1.0, 6.0)},
                                         {"gust_duration_s", uniform(rng, 2.0, 8.0)}, {"duration_s", duration_s}});
    d.end_of_events_s = t0 + duration_s;
    after_s = duration_s + 30.0 + peak_window_s;
  } else {  // power_loss
    slip(uniform(rng, 0.5, 2.0) * h.hpbw_deg);
    const double off_at_s = t0 + uniform(rng, 2.5, 6.0);
    const double off_s = uniform(rng, 0.5, 5.0);
    d.events_toml += event_toml("power_loss", {{"t_s", off_at_s}, {"duration_s", off_s}});
    d.end_of_events_s = off_at_s + off_s;
    after_s = 180.0 + peak_window_s;
  }
  d.duration_s = t0 + after_s;
  return d;
}

// The aa-sim command that runs the same scenario (bash: the events through a
// process substitution, the keys as --set).
std::string command_line(const Draw& d, double ended_s) {
  std::string events;
  for (const char c : d.events_toml) events += c == '\n' ? std::string("\\n") : std::string(1, c);
  std::string cmd = "aa-sim <(printf '" + events + "')";
  for (const auto& s : d.sets) cmd += " --set " + s;
  char duration[48];
  std::snprintf(duration, sizeof duration, " --set sim.duration_s=%.3f", ended_s);  // whole ms, as the run's steps
  return cmd + duration;
}

struct Result {
  std::string outcome;
  bool success = false;
  bool harmed = false;
  bool sidelobe = false;
  bool searched = false;
  bool early = false;        // the supervisor left monitor before the disturbance (a false trigger)
  bool in_budget = true;     // gross only: scan >= 3 deg/s
  double scan_dps = 0.0;     // gross: min(reading rate x HPBW / 3, slowest axis)
  std::string ended_in;      // the supervisor's mode at the end
  double detection_s = NAN;  // disturbance to trigger
  double realign_s = NAN;    // trigger to within 1 dB and staying
  double service_s = NAN;    // detection + realignment
  double final_loss_db = 0.0;
  double far_end_loss_db = 0.0;
  double self_inflicted_outage_s = 0.0;
  int relay_ops = 0;
  int alignments = 0;
  int hot_switches = 0;
  double sim_s = 0.0;
  double wall_s = 0.0;
  std::string error;  // a crash (exception): the bench exits 1
};

// The slowest axis's top speed at the firmware's drive limit (0.9 supply):
// K u / a on the motor, times the gear ratio, deg/s.
double slowest_axis_dps(const sim::ScenarioConfig& config) {
  double slowest = INFINITY;
  for (const plant::MotorParams* m : {&config.motor_h, &config.motor_v}) {
    const plant::MotorConstants c = plant::motor_constants(*m);
    slowest = std::min(slowest, c.tf_gain_k * 0.9 * config.supply_v / c.tf_pole_a_per_s * c.gear_ratio * 180.0 / std::numbers::pi);
  }
  return slowest;
}

Result run_one(const Draw& d, double axis_dps) {
  Result r;
  const auto wall_start = std::chrono::steady_clock::now();
  auto config = sim::parse_scenario(d.events_toml, "aa-bench envelope");
  for (const auto& s : d.sets) sim::apply_override(config, s);
  config.sim.duration_s = d.duration_s;
  sim::validate(config);
  sim::World world(config);
  sil::FirmwareHost host(world, sil::firmware_config_for(config));
  const std::string klass = kClasses[static_cast<std::size_t>(d.klass)].name;
  r.scan_dps = std::min(d.update_hz * d.hop.hpbw_deg / 3.0, axis_dps);
  r.in_budget = klass != "gross" || r.scan_dps >= kInBudgetScanDps;
  if (!host.ok()) {
    r.outcome = "refused";  // the firmware refused the configuration derived from the scenario
    r.ended_in = "-";
    r.sim_s = d.duration_s;
    return r;
  }
  sil::AlignmentMetrics metrics(1.0, kDisturbAtS);  // triggers before the disturbance are false ones
  sil::SettledStop settled(kDisturbAtS, d.end_of_events_s, kSettledS);
  while (world.time_s() < config.sim.duration_s) {
    host.step();
    metrics.observe(world, host);
    const fw::AlignmentSupervisor::Status status = host.firmware().alignment().status();
    if (settled.observe(world.time_s(), status.mode, status.relook_pending, host.powered())) break;
  }
  const sil::AlignmentOutcome a = metrics.finish(world, host);
  r.outcome = a.outcome;
  r.harmed = a.harmed;
  r.sidelobe = a.sidelobe_lock;
  r.searched = a.searches > 0;
  r.early = a.early_triggers > 0;
  r.ended_in = a.ended_in;
  if (a.trigger_time_s) r.detection_s = *a.trigger_time_s - kDisturbAtS;
  if (a.realign_time_s) r.realign_s = *a.realign_time_s;
  r.service_s = r.detection_s + r.realign_s;
  r.final_loss_db = a.final_loss_db;
  r.far_end_loss_db = a.far_end_loss_db;
  r.self_inflicted_outage_s = a.self_inflicted_outage_s;
  r.relay_ops = world.truth().relay_transfers;
  r.alignments = a.alignments;
  r.hot_switches = world.truth().hot_switches;
  r.sim_s = world.time_s();
  const bool realigned = a.outcome == "realigned" && !a.sidelobe_lock;
  if (klass == "rain" || klass == "wind") {
    r.success = !a.harmed && !r.searched;
  } else if (klass == "far_end") {
    r.success = !a.harmed && !r.searched && a.final_loss_db <= kFarEndPeakDb;
  } else if (klass == "gross" && !r.in_budget) {
    r.success = realigned || (!a.harmed && r.ended_in == std::string("parked"));
  } else {
    r.success = realigned;
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return r;
}

// A run as aa-sim runs it to the same end: the events as its scenario, the
// keys, and the bench's early end (--armed-from, --stop-settled, --events-end;
// the end of the events exact, as the bench compares it, not as the TOML rounds it).
nlohmann::ordered_json listing_of(const Draw& d, double step_s) {
  // The bench steps while time < duration: its last step, in whole steps (aa-sim rounds its duration to one).
  auto steps = static_cast<uint64_t>(std::ceil(d.duration_s / step_s));
  while (steps > 0 && static_cast<double>(steps - 1) * step_s >= d.duration_s) --steps;
  while (static_cast<double>(steps) * step_s < d.duration_s) ++steps;
  char duration[48];
  std::snprintf(duration, sizeof duration, "sim.duration_s=%.17g", static_cast<double>(steps) * step_s);
  std::vector<std::string> sets = d.sets;
  sets.push_back(duration);
  char events_end[40];
  std::snprintf(events_end, sizeof events_end, "%.17g", d.end_of_events_s);
  return {{"class", kClasses[static_cast<std::size_t>(d.klass)].name}, {"index", d.index}, {"seed", d.seed},
          {"scenario", d.events_toml}, {"sets", sets},
          {"args", {"--armed-from", number_text(kDisturbAtS), "--stop-settled", number_text(kSettledS), "--events-end", events_end}}};
}

void write_listing(const std::vector<Draw>& draws, double step_s, const std::string& path) {
  std::ofstream file;
  if (path != "-") file.open(path);
  std::ostream& out = path == "-" ? std::cout : file;
  for (const Draw& d : draws) out << listing_of(d, step_s).dump() << '\n';
  out.flush();
  if (!out) throw std::runtime_error("cannot write " + path);
}

double percentile(std::vector<double> v, double p) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::lround(p * static_cast<double>(v.size() - 1)))];
}

// The label a run is reported under: its class, the gross class in two parts.
std::string label_of(const Draw& d, const Result& r) {
  const std::string name = kClasses[static_cast<std::size_t>(d.klass)].name;
  if (name != "gross") return name;
  return r.in_budget ? "gross_in_budget" : "gross_out_budget";
}

const char* rate_band(double hz) { return hz <= 5.0 ? "<=5Hz" : hz <= 30.0 ? "5-30Hz" : ">30Hz"; }
const char* beam_band(double deg) { return deg <= 0.5 ? "0.2-0.5deg" : deg <= 1.5 ? "0.5-1.5deg" : "1.5-6deg"; }

void print_header_row() {
  std::printf("%-30s %5s %6s %5s %5s %6s %6s %6s %7s %7s %7s %7s %7s %7s %7s %6s %4s\n", "class / band", "runs", "succ%",
              "harm", "early", "notrig", "search", "det_md", "real_md", "real95", "svc_md", "svc95", "loss_md", "loss95", "far_md",
              "relay/a", "hot");
}

void print_row(const std::string& label, const std::vector<const Result*>& rs) {
  if (rs.empty()) return;
  int ok = 0, harmed = 0, early = 0, notrig = 0, searched = 0, relay = 0, alignments = 0, hot = 0;
  std::vector<double> det, real, svc, loss, far;
  for (const Result* r : rs) {
    ok += r->success;
    harmed += r->harmed;
    early += r->early;
    notrig += r->outcome == "no_trigger";
    searched += r->searched;
    relay += r->relay_ops;
    alignments += r->alignments;
    hot += r->hot_switches;
    det.push_back(r->detection_s);
    real.push_back(r->realign_s);
    svc.push_back(r->service_s);
    loss.push_back(r->final_loss_db);
    far.push_back(r->far_end_loss_db);
  }
  const double n = static_cast<double>(rs.size());
  std::printf("%-30s %5zu %6.1f %5d %5d %6d %6d %6.2f %7.2f %7.2f %7.2f %7.2f %7.2f %7.2f %7.2f %6.1f %4d\n", label.c_str(),
              rs.size(), 100.0 * ok / n, harmed, early, notrig, searched, percentile(det, 0.5), percentile(real, 0.5),
              percentile(real, 0.95), percentile(svc, 0.5), percentile(svc, 0.95), percentile(loss, 0.5),
              percentile(loss, 0.95), percentile(far, 0.5), alignments > 0 ? static_cast<double>(relay) / alignments : 0.0,
              hot);
}

nlohmann::ordered_json json_of(const Draw& d, const Result& r) {
  const auto num = [](double v) { return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v); };
  return {{"class", kClasses[static_cast<std::size_t>(d.klass)].name}, {"index", d.index}, {"seed", d.seed},
          {"label", label_of(d, r)}, {"frequency_ghz", d.hop.frequency_ghz}, {"diameter_m", d.hop.diameter_m},
          {"taper_p", d.hop.taper_p}, {"far_diameter_m", d.hop.far_diameter_m}, {"far_taper_p", d.hop.far_taper_p},
          {"distance_km", d.hop.distance_km}, {"modulation", d.hop.modulation}, {"rx_threshold_dbm", d.hop.threshold_dbm},
          {"clear_sky_margin_db", d.hop.margin_db}, {"tx_power_dbm", d.hop.tx_power_dbm}, {"hpbw_deg", d.hop.hpbw_deg},
          {"far_hpbw_deg", d.hop.far_hpbw_deg}, {"update_hz", d.update_hz}, {"outcome", r.outcome},
          {"success", r.success}, {"harmed", r.harmed}, {"searched", r.searched}, {"early_trigger", r.early}, {"sidelobe_lock", r.sidelobe},
          {"ended_in", r.ended_in}, {"detection_s", num(r.detection_s)}, {"realign_s", num(r.realign_s)},
          {"slip_to_service_s", num(r.service_s)}, {"final_loss_db", r.final_loss_db},
          {"far_end_loss_db", r.far_end_loss_db}, {"self_inflicted_outage_s", r.self_inflicted_outage_s},
          {"relay_ops", r.relay_ops}, {"alignments", r.alignments}, {"hot_switches", r.hot_switches},
          {"scan_dps", r.scan_dps}, {"in_budget", r.in_budget}, {"sim_s", r.sim_s}, {"wall_s", r.wall_s},
          {"error", r.error}, {"command", command_line(d, r.sim_s)}};
}

}  // namespace

int run_envelope_bench(const EnvelopeBenchOptions& o) {
  // Draws of keys this aa-sim does not have are left out, with a note.
  std::vector<ReadingDraw> readings;
  const auto keys = sim::list_keys();
  for (const ReadingDraw& r : kReadingDraws) {
    if (std::any_of(keys.begin(), keys.end(), [&](const sim::KeyDoc& k) { return k.key == r.key; })) {
      readings.push_back(r);
    } else {
      std::printf("note: aa-sim has no key %s (aa-sim --list-keys): not drawn\n", r.key);
    }
  }
  const auto defaults = sim::parse_scenario("", "aa-bench envelope");
  const double search_budget_s = sil::firmware_config_for(defaults).align.search_budget_s;
  const double axis_dps = slowest_axis_dps(defaults);

  std::vector<Draw> draws;
  for (int c = 0; c < static_cast<int>(kClasses.size()); ++c) {
    if (o.only_class && *o.only_class != kClasses[static_cast<std::size_t>(c)].name) continue;
    for (int i = 0; i < o.runs; ++i) draws.push_back(draw_run(o.seed, c, i, readings, search_budget_s));
  }
  if (o.list_path) {
    write_listing(draws, defaults.sim.step_s, *o.list_path);
    return 0;
  }
  std::vector<Result> results(draws.size());
  std::atomic<std::size_t> next{0};
  const auto wall_start = std::chrono::steady_clock::now();
  const auto worker = [&] {
    for (std::size_t i = next++; i < draws.size(); i = next++) {
      try {
        results[i] = run_one(draws[i], axis_dps);
      } catch (const std::exception& e) {
        results[i].outcome = "crash";
        results[i].error = e.what();
      }
    }
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < o.jobs; ++j) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  std::printf("aa-bench envelope: %d runs per class, base seed %llu, %d jobs; firmware search budget %.0f s; slowest axis %.2f deg/s\n",
              o.runs, static_cast<unsigned long long>(o.seed), o.jobs, search_budget_s, axis_dps);
  std::printf("hop: 6-86 GHz log-uniform; dishes 0.2-1.8 m, taper 0-2 at each end (ours redrawn unless HPBW 0.2-6 deg);\n"
              "  0.5-30 km log-uniform; threshold QPSK -85 | 16QAM -80 | 64QAM -75 | 256QAM -70 dBm; nominal RSL 25-55 dB above\n"
              "  it and <= -27 dBm; tx power from the budget, redrawn unless 0-30 dBm; P.838-3 (H) and P.676 for the frequency.\n");
  std::printf("reading:");
  for (const ReadingDraw& r : readings) std::printf(" %s %s %g..%g;", r.key, r.log_scale ? "log-uniform" : "uniform", r.lo, r.hi);
  std::printf("\nsuccess rules (harmed: self-inflicted outage > %.1f s, or ending > %.1f dB worse than holding still):\n",
              sil::kHarmOutageBoundS, sil::kHarmFinalLossDb);
  for (const ClassSpec& c : kClasses) std::printf("  %-11s %s\n", c.name, c.rule);
  std::printf("  gross coverage bound: scan = min(reading rate x HPBW / 3, slowest axis) deg/s; in budget when >= %.0f deg/s\n",
              kInBudgetScanDps);
  std::printf("windows after the disturbance: in_lobe, far_end 60 s, near, power_loss 180 s, each + %.0f update periods (a\n"
              "  peak needs readings, not seconds); gross the search budget + 120 s; rain, wind the event + 60 / 30 s + as many update periods\n",
              kPeakReadings);
  std::printf("columns: det = disturbance to trigger, real = trigger to within 1 dB and staying, svc = det + real (s); loss =\n"
              "  our final pointing loss, far = far-end loss (dB); md = median, 95 = 95th percentile; relay/a = relay operations\n"
              "  per alignment started; search = runs that entered acquire; early = runs where the supervisor left monitor\n"
              "  before the disturbance (false trigger); refused = the firmware refused the configuration\n\n");

  std::vector<std::string> order;
  std::map<std::string, std::vector<const Result*>> by_label, by_rate, by_beam;
  for (std::size_t i = 0; i < draws.size(); ++i) {
    const std::string label = label_of(draws[i], results[i]);
    if (std::find(order.begin(), order.end(), label) == order.end()) order.push_back(label);
    by_label[label].push_back(&results[i]);
    by_rate[label + " " + rate_band(draws[i].update_hz)].push_back(&results[i]);
    by_beam[label + " " + beam_band(draws[i].hop.hpbw_deg)].push_back(&results[i]);
  }
  print_header_row();
  for (const auto& label : order) print_row(label, by_label[label]);
  std::printf("\nby reading rate:\n");
  print_header_row();
  for (const auto& label : order) {
    for (const char* band : {"<=5Hz", "5-30Hz", ">30Hz"}) print_row(label + " " + band, by_rate[label + " " + band]);
  }
  std::printf("\nby beamwidth:\n");
  print_header_row();
  for (const auto& label : order) {
    for (const char* band : {"0.2-0.5deg", "0.5-1.5deg", "1.5-6deg"}) print_row(label + " " + band, by_beam[label + " " + band]);
  }

  std::map<std::string, int> outcomes;
  int crashes = 0;
  double sim_total_s = 0.0;
  for (const Result& r : results) {
    ++outcomes[r.outcome];
    crashes += r.outcome == "crash";
    sim_total_s += r.sim_s;
  }
  std::printf("\noutcomes:");
  for (const auto& [name, n] : outcomes) std::printf(" %s %d", name.c_str(), n);
  std::printf("\nfirst failures per class (reproduce with the command):\n");
  std::map<std::string, int> shown;
  for (std::size_t i = 0; i < draws.size(); ++i) {
    const std::string label = label_of(draws[i], results[i]);
    if (results[i].success || shown[label]++ >= 2) continue;
    std::printf("  %s #%d %s (ended in %s, loss %.2f dB%s)\n    %s\n", label.c_str(), draws[i].index, results[i].outcome.c_str(),
                results[i].ended_in.c_str(), results[i].final_loss_db, results[i].harmed ? ", harmed" : "",
                command_line(draws[i], results[i].sim_s).c_str());
  }
  std::printf("\nwall %.1f s for %zu runs (%.1f s per 100 runs, %d jobs); %.0f simulated s\n", wall_s, draws.size(),
              100.0 * wall_s / std::max<std::size_t>(1, draws.size()), o.jobs, sim_total_s);
  if (o.json_path) {
    nlohmann::ordered_json runs = nlohmann::json::array();
    for (std::size_t i = 0; i < draws.size(); ++i) runs.push_back(json_of(draws[i], results[i]));
    std::ofstream out(*o.json_path);
    out << nlohmann::ordered_json{{"base_seed", o.seed}, {"runs_per_class", o.runs}, {"search_budget_s", search_budget_s},
                                  {"runs", runs}}.dump(2)
        << '\n';
  }
  for (const Result& r : results) {
    if (!r.error.empty()) std::fprintf(stderr, "aa-bench envelope: a run crashed: %s\n", r.error.c_str());
  }
  return crashes > 0 ? 1 : 0;
}

}  // namespace aa::bench
