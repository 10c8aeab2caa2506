#include "bench_align.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aa/plant/link.hpp"
#include "aa/sil/alignment_metrics.hpp"
#include "aa/sil/firmware_host.hpp"
#include "baselines.hpp"

namespace aa::bench {
namespace {

constexpr double kSlipAtS = 12.0;  // after the firmware has stored its commissioned position

struct SlipClass {
  const char* name;
  double min_deg;  // offset of the slip from the beam, drawn uniformly
  double max_deg;
  double budget_s;  // time allowed after the slip
};

struct Slip {
  double az_deg;
  double el_deg;
};

struct RunResult {
  bool success = false;
  bool untriggered = false;
  bool triggered = false;
  bool sidelobe = false;
  double realign_s = 0.0;
  double final_loss_db = 0.0;
  int relay_switches = 0;
  int hot_switches = 0;
  int hard_stops = 0;
  double outage_s = 0.0;  // true RSL below the receiver threshold, from the slip to the end of the run
};

struct Stats {
  std::string klass;
  std::string controller;
  int runs = 0;
  int successes = 0;
  double median_s = NAN;
  double p95_s = NAN;
  double median_loss_db = NAN;
  double mean_switches = 0.0;
  double median_switches = NAN;
  double median_outage_s = NAN;  // over the triggered runs
  double p95_outage_s = NAN;
  int hot_switches = 0;
  int sidelobes = 0;
  int hard_stops = 0;
  int untriggered = 0;
};

Slip draw_slip(const SlipClass& c, double hpbw_deg, int seed) {
  std::mt19937_64 rng(static_cast<uint64_t>(seed) * 7919u + 13u);
  const double lo = c.min_deg < 0 ? 0.0 : c.min_deg;
  const double hi = c.max_deg < 0 ? hpbw_deg : c.max_deg;
  std::uniform_real_distribution<double> magnitude(lo, hi);
  std::uniform_real_distribution<double> direction(0.0, 2.0 * std::numbers::pi);
  const double m = magnitude(rng);
  const double phi = direction(rng);
  return {m * std::cos(phi), m * std::sin(phi)};
}

sim::ScenarioConfig base_scenario(const AlignBenchOptions& o) {
  auto config = sim::parse_scenario("", "aa-bench align");
  for (const std::string& s : o.sets) sim::apply_override(config, s);
  return config;
}

sim::ScenarioConfig align_scenario(const Slip& slip, int seed, const AlignBenchOptions& o, double budget_s) {
  auto config = base_scenario(o);
  config.sim.seed = static_cast<uint64_t>(seed);
  config.sim.duration_s = kSlipAtS + budget_s;
  config.rsl.noise_db_rms = o.noise_db_rms;
  config.rsl.resolution_db = o.resolution_db;
  sim::Event e;
  e.kind = sim::EventKind::slip;
  e.t_s = kSlipAtS;
  e.az_deg = slip.az_deg;
  e.el_deg = slip.el_deg;
  config.events.push_back(e);
  return config;
}

// This world step's share of the outage: seconds with the true RSL below the
// receiver threshold, counted from the slip (before it the link is up).
double below_threshold_s(const sim::World& world) {
  const bool down = world.time_s() > kSlipAtS && world.truth().rsl_true_dbm < world.config().link.rx_threshold_dbm;
  return down ? world.step_s() : 0.0;
}

RunResult run_firmware(const Slip& slip, int seed, const AlignBenchOptions& o, double budget_s) {
  const auto config = align_scenario(slip, seed, o, budget_s);
  sim::World world(config);
  sil::FirmwareHost host(world, sil::firmware_config_for(config));
  sil::AlignmentMetrics metrics;
  double monitor_since_s = -1.0;
  double outage_s = 0.0;
  while (world.time_s() < config.sim.duration_s) {
    host.step();
    metrics.observe(world, host);
    outage_s += below_threshold_s(world);
    const bool monitoring = host.firmware().alignment().mode() == fw::AlignMode::monitor;
    if (!monitoring || world.time_s() < kSlipAtS + 3.0) monitor_since_s = -1.0;
    else if (monitor_since_s < 0) monitor_since_s = world.time_s();
    if (monitor_since_s >= 0 && world.time_s() - monitor_since_s > 5.0) break;  // settled, and stayed
  }
  const sil::AlignmentOutcome a = metrics.finish(world, host);
  RunResult r;
  r.untriggered = a.outcome == "no_trigger" && a.final_loss_db <= 1.0;  // the slip left the link within 1 dB
  r.triggered = a.trigger_time_s.has_value();
  r.success = (a.outcome == "realigned" && !a.sidelobe_lock) || r.untriggered;
  r.sidelobe = a.sidelobe_lock;
  r.realign_s = a.realign_time_s.value_or(NAN);
  r.final_loss_db = a.final_loss_db;
  r.relay_switches = world.truth().relay_transfers;
  r.hot_switches = world.truth().hot_switches;
  r.hard_stops = world.truth().hard_stop_contacts;
  r.outage_s = outage_s;
  return r;
}

// The paper's approach, reconstructed (the paper reports step responses of
// its closed loop, not a search): a comparator watches the RSL (the ODU's AGC
// voltage, RC-filtered with 0.5 s as a comparator input would be, so noise
// alone does not flip it) against the desired level; below it, the
// controller steps one axis (each step a setpoint change its PID carries out)
// until the RSL crosses the level, reversing when it gets worse, then the
// other axis. It is judged by the firmware's rule: within 1 dB of the peak
// and staying there (the mount is held kStayS after the controller stops).
RunResult run_paper(const Slip& slip, int seed, const AlignBenchOptions& o, double budget_s,
                    const std::function<std::unique_ptr<Baseline>(int axis)>& make) {
  const auto config = align_scenario(slip, seed, o, budget_s);
  DirectDrive rig(config, 0);
  sim::World& world = rig.world();
  const double desired_dbm = world.link().nominal_rsl_dbm() - 3.0;
  constexpr double kStepDeg = 0.5;   // a quarter of the beamwidth
  constexpr double kWaitS = 20.0;    // the longest a step is given to settle
  constexpr double kComparatorTauS = 0.5;
  double comparator_dbm = world.truth().rsl_meas_dbm;
  constexpr double kStayS = 5.0;
  constexpr double kToleranceDb = 1.0;  // the firmware's "realigned" (AlignmentMetrics)
  double trigger_s = -1.0;
  double last_outside_s = 0.0;  // last time the loss was beyond the tolerance, after the trigger
  double outage_s = 0.0;
  const auto loss_db = [&] { return world.antenna().peak_gain_dbi() - world.truth().rx_gain_dbi; };
  const auto step = [&](Q16_16 volts) {
    rig.drive(volts);
    outage_s += below_threshold_s(world);
    comparator_dbm += (world.truth().rsl_meas_dbm - comparator_dbm) * config.sim.step_s / kComparatorTauS;
    if (trigger_s >= 0 && loss_db() > kToleranceDb) last_outside_s = world.time_s();
  };
  while (world.time_s() < kSlipAtS + 0.5) step(Q16_16{});
  while (world.time_s() < config.sim.duration_s && trigger_s < 0) {
    step(Q16_16{});
    if (comparator_dbm < desired_dbm) trigger_s = world.time_s();
  }
  const auto restored = [&] { return comparator_dbm >= desired_dbm; };
  for (int axis = 0; axis < 2 && !restored() && world.time_s() < config.sim.duration_s; ++axis) {
    rig.select(axis);
    auto controller = make(axis);
    Q16_16 setpoint = rig.angle_deg();
    controller->start(setpoint);
    double direction = 1.0;
    double previous_dbm = comparator_dbm;
    int reversals = 0;
    while (!restored() && reversals < 2 && world.time_s() < config.sim.duration_s) {
      const double next = std::clamp(setpoint.raw() / 65536.0 + direction * kStepDeg, -44.0, 44.0);
      setpoint = Q16_16::from_raw(static_cast<int32_t>(std::lround(next * 65536.0)));
      const double step_end = world.time_s() + kWaitS;
      while (world.time_s() < step_end && !restored()) {
        step(controller->step(setpoint, rig.angle_deg()));
        if (std::abs((setpoint - rig.angle_deg()).raw() / 65536.0) < 0.05 && std::abs(world.truth().rate_dps[axis]) < 0.05) break;
      }
      const double now_dbm = comparator_dbm;
      if (now_dbm < previous_dbm - 0.5) {
        direction = -direction;
        ++reversals;
      }
      previous_dbm = now_dbm;
    }
  }
  const double stay_until_s = world.time_s() + kStayS;
  while (world.time_s() < stay_until_s) step(Q16_16{});
  RunResult r;
  r.final_loss_db = loss_db();
  // Never below its level: nothing to do by its rule; by the shared rule a
  // success only if the slip left the link within 1 dB (as for the firmware).
  r.untriggered = trigger_s < 0 && r.final_loss_db <= kToleranceDb;
  r.triggered = trigger_s >= 0;
  r.success = r.final_loss_db <= kToleranceDb;
  r.realign_s = r.success && r.triggered ? std::max(0.0, last_outside_s - trigger_s) : NAN;
  r.sidelobe = r.success && world.truth().pointing_error_deg > world.antenna().first_null_deg();
  r.relay_switches = world.truth().relay_transfers;
  r.hot_switches = world.truth().hot_switches;
  r.hard_stops = world.truth().hard_stop_contacts;
  r.outage_s = outage_s;
  return r;
}

// The physical limit: knowing the offset, each joint moves time-optimally,
// one after the other, with one relay transfer between.
double oracle_s(const sim::ScenarioConfig& config, const Slip& slip) {
  const double relay_s = config.relay.operate_s + config.relay.bounce_s;
  return time_optimal_s(config, 0, slip.az_deg) + relay_s + time_optimal_s(config, 1, slip.el_deg);
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::lround(p * static_cast<double>(v.size() - 1)));
  return v[i];
}

Stats summarize(const std::string& klass, const std::string& controller, const std::vector<RunResult>& runs) {
  Stats s;
  s.klass = klass;
  s.controller = controller;
  s.runs = static_cast<int>(runs.size());
  std::vector<double> times;
  std::vector<double> losses;
  std::vector<double> switches;
  std::vector<double> outages;
  for (const RunResult& r : runs) {
    switches.push_back(r.relay_switches);
    if (r.triggered) outages.push_back(r.outage_s);
    if (r.success) ++s.successes;
    if (r.untriggered) ++s.untriggered;
    else if (r.success) times.push_back(r.realign_s);
    losses.push_back(r.final_loss_db);
    s.mean_switches += r.relay_switches;
    s.hot_switches += r.hot_switches;
    s.sidelobes += r.sidelobe ? 1 : 0;
    s.hard_stops += r.hard_stops;
  }
  s.mean_switches /= std::max(1, s.runs);
  s.median_s = percentile(times, 0.5);
  s.p95_s = percentile(times, 0.95);
  s.median_loss_db = percentile(losses, 0.5);
  s.median_switches = percentile(switches, 0.5);
  s.median_outage_s = percentile(outages, 0.5);
  s.p95_outage_s = percentile(outages, 0.95);
  return s;
}

}  // namespace

int run_align_bench(const AlignBenchOptions& o) {
  const auto base = base_scenario(o);
  const plant::LinkBudget link(base.link);
  const plant::AntennaPattern antenna(base.link.local_antenna, link.frequency_hz());
  const double hpbw = antenna.hpbw_deg();
  const std::vector<SlipClass> classes = {
      {"in_lobe", -1, -1, 120.0}, {"near", 1.0, 5.0, 300.0}, {"gross", 5.0, 30.0, 1200.0}};
  // The paper's PID variants, placed on each axis's model as in aa-bench servo.
  const auto model = [&](int axis) {
    const plant::MotorConstants c = plant::motor_constants(axis == 0 ? base.motor_h : base.motor_v);
    return std::pair{c.tf_pole_a_per_s, c.tf_gain_k * c.gear_ratio * 180.0 / std::numbers::pi};
  };
  const std::vector<std::pair<std::string, std::function<std::unique_ptr<Baseline>(int)>>> paper = {
      {"paper_rcx_pid", [&](int axis) {
         const auto [a, b] = model(axis);
         const PidGains g = place(a, b, 1.7656, 0.6071, 1.0);
         return std::unique_ptr<Baseline>(std::make_unique<ParallelPid>(g.kp, g.ki, g.kd));
       }},
      {"paper_lpf", [&](int axis) {
         const auto [a, b] = model(axis);
         const double p = 0.35;
         return std::unique_ptr<Baseline>(
             std::make_unique<FilteredPid>(place(a, b, 3 * p, 3 * p * p, p * p * p), base.supply_v));
       }},
      {"paper_prefilter_leadlag", [&](int axis) {
         const auto [a, b] = model(axis);
         const double p = 0.45;
         return std::unique_ptr<Baseline>(std::make_unique<PrefilterLeadLagPid>(
             place(a, b, 3 * p, 3 * p * p, p * p * p), base.supply_v, 1.0 / p / 2, 0.9 * p, 3 * 0.9 * p));
       }},
  };

  std::vector<Stats> table;
  nlohmann::ordered_json runs_json = nlohmann::json::array();
  for (const SlipClass& c : classes) {
    if (o.only_class && *o.only_class != c.name) continue;
    std::vector<RunResult> ours;
    std::vector<double> oracle;
    for (int seed = 1; seed <= o.seeds; ++seed) {
      const Slip slip = draw_slip(c, hpbw, seed);
      const RunResult r = run_firmware(slip, seed, o, c.budget_s);
      ours.push_back(r);
      oracle.push_back(oracle_s(base, slip));
      runs_json.push_back({{"class", c.name}, {"seed", seed}, {"slip_az_deg", slip.az_deg}, {"slip_el_deg", slip.el_deg},
                           {"success", r.success}, {"realign_s", std::isnan(r.realign_s) ? nlohmann::json(nullptr) : nlohmann::json(r.realign_s)},
                           {"final_loss_db", r.final_loss_db}, {"relay_switches", r.relay_switches},
                           {"outage_s", r.outage_s}, {"hot_switches", r.hot_switches}, {"sidelobe", r.sidelobe}, {"oracle_s", oracle.back()}});
    }
    table.push_back(summarize(c.name, "firmware", ours));
    Stats limit;
    limit.klass = c.name;
    limit.controller = "oracle (time-optimal)";
    limit.runs = o.seeds;
    limit.successes = o.seeds;
    limit.median_s = percentile(oracle, 0.5);
    limit.p95_s = percentile(oracle, 0.95);
    limit.median_loss_db = 0.0;
    limit.mean_switches = 1.0;
    table.push_back(limit);
    for (const auto& [name, make] : paper) {
      if (o.baseline_seeds == 0) break;  // the paper's side not asked for
      // At least kPaperTriggered runs the comparator acted on (more seeds
      // drawn until then, up to a cap), so its times are not from a handful.
      constexpr int kPaperTriggered = 10;
      const int cap = std::max(o.baseline_seeds, 10 * kPaperTriggered);
      std::vector<RunResult> theirs;
      int triggered = 0;
      for (int seed = 1; seed <= cap && (seed <= o.baseline_seeds || triggered < kPaperTriggered); ++seed) {
        theirs.push_back(run_paper(draw_slip(c, hpbw, seed), seed, o, c.budget_s, make));
        triggered += theirs.back().triggered ? 1 : 0;
      }
      table.push_back(summarize(c.name, name, theirs));
    }
  }

  std::printf("aa-bench align: random slips, RSL noise %.2f dB rms, resolution %.2f dB; realign = trigger until the "
              "pointing loss is within 1 dB and stays\n", o.noise_db_rms, o.resolution_db);
  for (const std::string& set : o.sets) std::printf("  --set %s\n", set.c_str());
  std::printf("success, both sides: within 1 dB of the peak at the end and staying there (untrig: runs with nothing to do,\n"
              " the slip left the link within 1 dB; they count as successes and are left out of the times)\n");
  std::printf("paper_*: a reconstruction of the paper's threshold comparator with its PID variants (the paper reports step\n"
              " responses of its closed loop (115-150 s, 22 s, 18 s), not a search); at least 10 triggered runs per class\n");
  std::printf("outage_s: seconds the true RSL was below the receiver threshold from the slip on (triggered runs;\n"
              " the oracle's path is not simulated); switches: relay transfers per run, mean and median\n");
  std::printf("%-8s %-24s %5s %8s %7s %9s %9s %9s %8s %6s %10s %10s %4s %5s %5s %8s\n", "class", "controller", "runs",
              "success", "untrig", "median_s", "p95_s", "loss_dB", "switches", "sw_med", "outage_med", "outage_p95",
              "hot", "side", "stops", "x_oracle");
  for (const Stats& s : table) {
    double oracle_median = NAN;
    for (const Stats& o2 : table) {
      if (o2.klass == s.klass && o2.controller.rfind("oracle", 0) == 0) oracle_median = o2.median_s;
    }
    const double ratio = s.median_s / oracle_median;
    std::printf("%-8s %-24s %5d %7.1f%% %7d %9.2f %9.2f %9.2f %8.1f %6.0f %10.2f %10.2f %4d %5d %5d %8.1f\n",
                s.klass.c_str(), s.controller.c_str(), s.runs, 100.0 * s.successes / std::max(1, s.runs), s.untriggered,
                s.median_s, s.p95_s, s.median_loss_db, s.mean_switches, s.median_switches, s.median_outage_s,
                s.p95_outage_s, s.hot_switches, s.sidelobes, s.hard_stops, ratio);
  }
  if (o.json_path) {
    nlohmann::ordered_json rows = nlohmann::json::array();
    for (const Stats& s : table) {
      rows.push_back({{"class", s.klass}, {"controller", s.controller}, {"runs", s.runs}, {"successes", s.successes},
                      {"untriggered", s.untriggered},
                      {"median_s", s.median_s}, {"p95_s", s.p95_s}, {"median_loss_db", s.median_loss_db},
                      {"mean_relay_switches", s.mean_switches}, {"median_relay_switches", s.median_switches},
                      {"median_outage_s", s.median_outage_s}, {"p95_outage_s", s.p95_outage_s}, {"hot_switches", s.hot_switches},
                      {"sidelobes_accepted", s.sidelobes}, {"hard_stop_contacts", s.hard_stops}});
    }
    std::ofstream out(*o.json_path);
    out << nlohmann::ordered_json{{"summary", rows}, {"runs", runs_json}}.dump(2) << '\n';
  }
  return 0;
}

}  // namespace aa::bench
