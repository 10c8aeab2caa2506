#include "bench_python.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aa/plant/motor.hpp"
#include "aa/sim/scenario.hpp"

namespace aa::bench {
namespace {

constexpr double kStepS = 0.001;
// Small enough that the derivative's kick on the step (kd / dt x step) stays
// inside the supply: the loop is linear, as python-control's is.
constexpr double kSetpointDeg = 0.01;
constexpr int kSampleEvery = 1000;  // responses compared once a simulated second

struct Loop {
  double a, b;         // plant b / (s (s + a)), load deg per V
  double kp, ki, kd;   // V/deg, V/(deg s), V s/deg
  double supply_v;
};

// The horizontal axis and the paper's closed loop (its eq. 4.1):
// s^3 + 1.7656 s^2 + 0.6071 s + 1, the PID placed on b / (s (s + a)).
Loop paper_loop(const sim::ScenarioConfig& config) {
  const plant::MotorConstants c = plant::motor_constants(config.motor_h);
  const double a = c.tf_pole_a_per_s;
  const double b = c.tf_gain_k * c.gear_ratio * 180.0 / std::numbers::pi;
  return {a, b, 0.6071 / b, 1.0 / b, (1.7656 - a) / b, config.supply_v};
}

struct OurRun {
  double wall_s;
  double max_abs_volts;
  std::vector<double> samples_deg;
};

// The simulator's own axis model (GearedMotorAxis: exact ZOH over the step)
// and the same PID in double, one step at a time.
OurRun run_ours(const Loop& loop, const sim::ScenarioConfig& config, uint64_t steps) {
  plant::GearedMotorAxis axis(config.motor_h, config.supply_v, config.mount.travel);
  OurRun run{0.0, 0.0, {}};
  run.samples_deg.reserve(steps / kSampleEvery + 1);
  double integral = 0.0;
  double previous_error = 0.0;
  const auto start = std::chrono::steady_clock::now();
  for (uint64_t k = 0; k < steps; ++k) {
    const double y_deg = axis.load_angle_rad() * 180.0 / std::numbers::pi;
    if (k % kSampleEvery == 0) run.samples_deg.push_back(y_deg);
    const double error = kSetpointDeg - y_deg;
    integral += error;
    const double u = loop.kp * error + loop.ki * kStepS * integral + loop.kd * (error - previous_error) / kStepS;
    previous_error = error;
    run.max_abs_volts = std::max(run.max_abs_volts, std::abs(u));
    axis.step(kStepS, plant::Terminal::driven, u);
  }
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int run_python_compare(const PythonCompareOptions& options) {
  const auto config = sim::parse_scenario(sim::default_scenario_toml(), "<built-in default>");
  const Loop loop = paper_loop(config);
  const auto steps = static_cast<uint64_t>(std::llround(options.simulated_s / kStepS));
  std::vector<double> ours_s;
  OurRun ours{};
  for (int r = 0; r < options.repeats; ++r) {
    ours = run_ours(loop, config, steps);
    ours_s.push_back(ours.wall_s);
  }
  const nlohmann::json args{{"a", loop.a}, {"b", loop.b}, {"kp", loop.kp}, {"ki", loop.ki}, {"kd", loop.kd},
                            {"dt_s", kStepS}, {"duration_s", options.simulated_s}, {"step_deg", kSetpointDeg},
                            {"every", kSampleEvery}, {"repeats", options.repeats}};
  const std::string script = std::string(AA_SOURCE_DIR) + "/tools/servo_loop_python.py";
  const std::string python = options.python.empty() ? std::string(AA_SOURCE_DIR) + "/.venv/bin/python" : options.python;
  const std::string command = "'" + python + "' '" + script + "' '" + args.dump() + "'";
  std::string output;
  if (std::FILE* pipe = popen(command.c_str(), "r")) {
    std::array<char, 4096> buffer{};
    std::size_t n = 0;
    while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) output.append(buffer.data(), n);
    if (pclose(pipe) != 0) output.clear();
  }
  const auto theirs = nlohmann::json::parse(output, nullptr, false);
  if (theirs.is_discarded() || !theirs.contains("wall_s")) {
    std::fprintf(stderr, "aa-bench: %s did not run (python-control in that interpreter? tools/setup.sh makes .venv)\n",
                 command.substr(0, 200).c_str());
    return 1;
  }
  const auto their_samples = theirs["samples"].get<std::vector<double>>();
  double max_diff_deg = 0.0;
  for (std::size_t i = 0; i < std::min(their_samples.size(), ours.samples_deg.size()); ++i) {
    max_diff_deg = std::max(max_diff_deg, std::abs(their_samples[i] - ours.samples_deg[i]));
  }
  const double our_med = median(ours_s);
  const double their_med = median(theirs["wall_s"].get<std::vector<double>>());
  std::printf("aa-bench sim --compare-python: the paper's closed servo loop, horizontal axis: DC motor + gear\n"
              "  b/(s(s+a)) held over each step (ZOH), a = %.4f 1/s, b = %.4f deg/(s^2 V), and a parallel PID on\n"
              "  the error (kp %.4f V/deg, ki %.4f V/(deg s), kd %.4f V s/deg; closed loop s^3 + 1.7656 s^2 + 0.6071 s + 1),\n"
              "  a %.2f deg setpoint step, %d steps of %.0f ms = %.0f simulated s; 4 states on both sides\n",
              loop.a, loop.b, loop.kp, loop.ki, loop.kd, kSetpointDeg, static_cast<int>(steps), kStepS * 1000,
              options.simulated_s);
  std::printf("  %-46s %12s %14s\n", "", "wall s", "sim s / wall s");
  std::printf("  %-46s %12.5f %14.0f\n", "ours (GearedMotorAxis + PID, C++)", our_med, options.simulated_s / our_med);
  std::printf("  %-46s %12.5f %14.0f\n", "python-control forced_response (feedback, c2d)", their_med,
              options.simulated_s / their_med);
  std::printf("  ratio python / ours: %.0f x (medians of %d runs each)\n", their_med / our_med, options.repeats);
  std::printf("  responses differ by at most %.3g deg (of %.2f; sampled each second); peak |u| %.2f V of %.1f V (no clamp)\n",
              max_diff_deg, kSetpointDeg, ours.max_abs_volts, loop.supply_v);
  return 0;
}

}  // namespace aa::bench
