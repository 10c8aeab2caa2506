#include "bench_servo.hpp"

#include "baselines.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <numbers>
#include <vector>

#include <nlohmann/json.hpp>

#include "aa/fw/filters.hpp"
#include "aa/fw/pid.hpp"
#include "aa/plant/motor.hpp"
#include "aa/plant/time_optimal.hpp"
#include "aa/sil/firmware_host.hpp"

namespace aa::bench {
namespace {

constexpr double kBandDeg = 0.05;  // settled: within this of the target, and staying
constexpr std::array<double, 7> kMovesDeg = {0.5, 1, 2, 5, 10, 20, 45};

struct Sample {
  double t_s;
  double q_deg;
};

struct MoveResult {
  std::string controller;
  int axis = 0;
  double move_deg = 0.0;
  double bound_s = 0.0;
  bool settled = false;
  double settle_s = 0.0;
  double overshoot_pct = 0.0;
  int hot_switches = 0;
  int hard_stop_contacts = 0;
};

// Settle time (last exit from the band, from the command) and overshoot.
void measure(const std::vector<Sample>& samples, double t0_s, double target_deg, double move_deg, MoveResult& r) {
  double last_outside_s = t0_s;
  double overshoot_deg = 0.0;
  const double direction = move_deg > 0 ? 1.0 : -1.0;
  for (const Sample& s : samples) {
    if (s.t_s < t0_s) continue;
    if (std::abs(s.q_deg - target_deg) > kBandDeg) last_outside_s = s.t_s;
    overshoot_deg = std::max(overshoot_deg, (s.q_deg - target_deg) * direction);
  }
  r.settle_s = last_outside_s + kStepS - t0_s;
  r.overshoot_pct = 100.0 * overshoot_deg / std::abs(move_deg);
}

sim::ScenarioConfig bench_scenario(int axis, double q_start_deg) {
  auto config = sim::parse_scenario("", "aa-bench servo");
  config.rsl.noise_db_rms = 0.0;
  config.sim.duration_s = 7 * 86400.0;
  (axis == 0 ? config.mount.q1_init_deg : config.mount.q2_init_deg) = q_start_deg;
  return config;
}

// ---- the firmware, through its command port ---------------------------------

aamsg::command_t goto_command(int axis, double q_deg) {
  sim::CommandEntry entry;
  entry.kind = sim::CommandKind::go_to;
  (axis == 0 ? entry.q1_deg : entry.q2_deg) = q_deg;
  return sil::to_command(entry, 1);
}

MoveResult run_firmware(int axis, double move_deg) {
  const double start_deg = -move_deg / 2;
  const double target_deg = move_deg / 2;
  // Start 0.3 deg off and move to the start first, so the relay is on this
  // axis and the servo at rest when the measured move begins.
  auto config = bench_scenario(axis, start_deg - 0.3);
  sim::World world(config);
  sil::FirmwareHost host(world, sil::firmware_config_for(config));
  const auto& firmware = host.firmware();
  const auto axis_id = axis == 0 ? hal::Axis::q1 : hal::Axis::q2;
  host.send(goto_command(axis, start_deg));
  for (int i = 0; i < 5; ++i) host.step();  // the command port is read at 100 Hz
  while ((firmware.motion() != fw::Motion::idle || !firmware.servo(axis_id).in_position()) && world.time_s() < 30) host.step();
  for (int i = 0; i < 300; ++i) host.step();

  MoveResult r;
  r.controller = "firmware";
  r.axis = axis;
  r.move_deg = move_deg;
  r.bound_s = time_optimal_s(config, axis, move_deg);
  const double t0_s = world.time_s();
  host.send(goto_command(axis, target_deg));
  std::vector<Sample> samples;
  const double end_s = t0_s + 3.0 * r.bound_s + 3.0;
  while (world.time_s() < end_s) {
    host.step();
    samples.push_back({world.time_s(), world.truth().q_deg[axis]});
  }
  measure(samples, t0_s, target_deg, move_deg, r);
  r.settled = std::abs(samples.back().q_deg - target_deg) <= kBandDeg;
  r.hot_switches = world.truth().hot_switches;
  r.hard_stop_contacts = world.truth().hard_stop_contacts;
  return r;
}

MoveResult run_baseline(const std::string& name, int axis, double move_deg, double cap_s,
                        const std::function<std::unique_ptr<Baseline>()>& make) {
  const double start_deg = -move_deg / 2;
  const double target_deg = move_deg / 2;
  DirectDrive rig(bench_scenario(axis, start_deg), axis);
  auto controller = make();
  controller->start(q16(start_deg));
  MoveResult r;
  r.controller = name;
  r.axis = axis;
  r.move_deg = move_deg;
  r.bound_s = time_optimal_s(rig.config(), axis, move_deg);
  const double t0_s = rig.world().time_s();
  std::vector<Sample> samples;
  double inside_since_s = -1.0;
  while (rig.world().time_s() < t0_s + cap_s) {
    rig.drive(controller->step(q16(target_deg), rig.angle_deg()));
    const double t = rig.world().time_s();
    const double q = rig.world().truth().q_deg[axis];
    samples.push_back({t, q});
    if (std::abs(q - target_deg) > kBandDeg) inside_since_s = -1.0;
    else if (inside_since_s < 0) inside_since_s = t;
    if (inside_since_s >= 0 && t - inside_since_s > 30.0) break;  // settled and staying
  }
  measure(samples, t0_s, target_deg, move_deg, r);
  r.settled = inside_since_s >= 0 && rig.world().time_s() - inside_since_s > 30.0;
  r.hot_switches = rig.world().truth().hot_switches;
  r.hard_stop_contacts = rig.world().truth().hard_stop_contacts;
  return r;
}

// Ziegler-Nichols on the plant itself: a relay experiment (Astrom-Hagglund)
// with output +-d and hysteresis eps gives the ultimate gain and period,
// Ku = 4 d / (pi sqrt(A^2 - eps^2)), Tu; then Kp = 0.6 Ku, Ti = Tu/2, Td = Tu/8.
struct Ultimate {
  double ku_v_per_deg;
  double tu_s;
};

Ultimate relay_experiment(int axis) {
  constexpr double kRelayV = 2.0;
  constexpr double kHysteresisDeg = 0.05;
  DirectDrive rig(bench_scenario(axis, 0.0), axis);
  double u = kRelayV;
  std::vector<double> rising_s;
  double max_q = -1e9;
  double min_q = 1e9;
  double previous_error = 0.0;
  while (rig.world().time_s() < 20.0) {
    const double error = 0.0 - from_q16(rig.angle_deg());
    if (error > kHysteresisDeg) u = kRelayV;
    if (error < -kHysteresisDeg) u = -kRelayV;
    rig.drive(q16(u));
    const double t = rig.world().time_s();
    if (t > 10.0) {
      max_q = std::max(max_q, rig.world().truth().q_deg[axis]);
      min_q = std::min(min_q, rig.world().truth().q_deg[axis]);
      if (previous_error <= 0 && error > 0) rising_s.push_back(t);
    }
    previous_error = error;
  }
  const double amplitude = 0.5 * (max_q - min_q);
  const double tu = (rising_s.back() - rising_s.front()) / static_cast<double>(rising_s.size() - 1);
  return {4.0 * kRelayV / (std::numbers::pi * std::sqrt(std::max(amplitude * amplitude - kHysteresisDeg * kHysteresisDeg, 1e-12))), tu};
}

const char* axis_name(int axis) { return axis == 0 ? "q1 horizontal" : "q2 vertical"; }

}  // namespace

int run_servo_bench(const ServoBenchOptions& options) {
  const auto config = bench_scenario(0, 0.0);
  std::vector<MoveResult> results;
  nlohmann::ordered_json tuning;
  for (int axis = 0; axis < 2; ++axis) {
    const plant::MotorConstants c = plant::motor_constants(axis == 0 ? config.motor_h : config.motor_v);
    const double a = c.tf_pole_a_per_s;
    const double b = c.tf_gain_k * c.gear_ratio * 180.0 / std::numbers::pi;  // deg/s^2 per V at the load
    const double vmax = config.supply_v;
    const Ultimate ult = relay_experiment(axis);
    const PidGains zn{0.6 * ult.ku_v_per_deg, 0.6 * ult.ku_v_per_deg / (ult.tu_s / 2), 0.6 * ult.ku_v_per_deg * ult.tu_s / 8};
    // The paper's closed loop (its eq. 4.1): s^3 + 1.7656 s^2 + 0.6071 s + 1.
    const PidGains rcx = place(a, b, 1.7656, 0.6071, 1.0);
    // Its tunings, reconstructed as real triple poles giving the settling
    // times it reports (about 22 s and 18 s for the low-pass and the
    // pre-filter + lead-lag designs): (s + p)^3.
    const auto triple = [&](double p) { return place(a, b, 3 * p, 3 * p * p, p * p * p); };
    const PidGains lpf = triple(0.35);
    const PidGains pre = triple(0.45);
    tuning[axis_name(axis)] = {{"relay_ku_v_per_deg", ult.ku_v_per_deg}, {"relay_tu_s", ult.tu_s},
                               {"zn", {zn.kp, zn.ki, zn.kd}}, {"rcx", {rcx.kp, rcx.ki, rcx.kd}},
                               {"rcx_lpf", {lpf.kp, lpf.ki, lpf.kd}}, {"rcx_prefilter_leadlag", {pre.kp, pre.ki, pre.kd}}};
    for (const double move : kMovesDeg) {
      results.push_back(run_firmware(axis, move));
      results.push_back(run_baseline("textbook_zn", axis, move, options.baseline_cap_s,
                                     [&] { return std::make_unique<ParallelPid>(zn.kp, zn.ki, zn.kd); }));
      results.push_back(run_baseline("paper_rcx_pid", axis, move, options.baseline_cap_s,
                                     [&] { return std::make_unique<ParallelPid>(rcx.kp, rcx.ki, rcx.kd); }));
      results.push_back(run_baseline("paper_lpf", axis, move, options.baseline_cap_s,
                                     [&] { return std::make_unique<FilteredPid>(lpf, vmax); }));
      results.push_back(run_baseline("paper_prefilter_leadlag", axis, move, options.baseline_cap_s, [&] {
        return std::make_unique<PrefilterLeadLagPid>(pre, vmax, 1.0 / 0.45 / 2, 0.9 * 0.45, 3 * 0.9 * 0.45);
      }));
    }
  }

  std::printf("aa-bench servo: rest-to-rest moves, settle = within %.2f deg of the target and staying\n", kBandDeg);
  std::printf("%-14s %-24s %7s %9s %9s %7s %10s %4s %5s\n", "axis", "controller", "move", "bound_s", "settle_s", "ratio",
              "overshoot%", "hot", "stops");
  for (const MoveResult& r : results) {
    char settle[32];
    char ratio[32];
    if (r.settled) {
      std::snprintf(settle, sizeof settle, "%.3f", r.settle_s);
      std::snprintf(ratio, sizeof ratio, "%.2f", r.settle_s / r.bound_s);
    } else {
      std::snprintf(settle, sizeof settle, ">%.0f", options.baseline_cap_s);
      std::snprintf(ratio, sizeof ratio, "-");
    }
    std::printf("%-14s %-24s %7.1f %9.3f %9s %7s %10.2f %4d %5d\n", axis_name(r.axis), r.controller.c_str(), r.move_deg,
                r.bound_s, settle, ratio, r.overshoot_pct, r.hot_switches, r.hard_stop_contacts);
  }
  if (options.json_path) {
    nlohmann::ordered_json moves = nlohmann::json::array();
    for (const MoveResult& r : results) {
      moves.push_back({{"axis", r.axis}, {"controller", r.controller}, {"move_deg", r.move_deg},
                       {"bound_s", r.bound_s}, {"settled", r.settled}, {"settle_s", r.settle_s},
                       {"ratio", r.settle_s / r.bound_s}, {"overshoot_pct", r.overshoot_pct},
                       {"hot_switches", r.hot_switches}, {"hard_stop_contacts", r.hard_stop_contacts}});
    }
    std::ofstream out(*options.json_path);
    out << nlohmann::ordered_json{{"band_deg", kBandDeg}, {"tuning", tuning}, {"moves", moves}}.dump(2) << '\n';
  }
  return 0;
}

}  // namespace aa::bench
