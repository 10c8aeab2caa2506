// aa-bench: benchmarks that print figures (never pass/fail on time).
//   aa-bench sim [--seconds S] [--repeats N] [--json FILE] [--compare-python [--python-seconds S] [--python EXE]]
//   aa-bench servo [--json FILE] [--cap S]
//   aa-bench soak [--hours H] [--seed N] [--json FILE]
//   aa-bench align [--seeds N] [--baseline-seeds N] [--noise DB] [--resolution DB] [--json FILE] [--class NAME] [--set KEY=VALUE ...]
//   aa-bench faults [--runs N] [--seed N] [--timeout S] [--json FILE]
//   aa-bench rsl-map [SCENARIO] [--at-s T] [--q1-deg LO HI] [--q2-deg LO HI] [--step-deg D] [--csv FILE]
//   aa-bench envelope [--runs N] [--seed N] [--class NAME] [--jobs N] [--json FILE] [--list-runs FILE]
// Every option is checked as aa-sim's are (aa/cli/checks.hpp): finite numbers
// in a range, seeds in 0 .. 9e15, one-line errors with exit code 2.
#include <algorithm>
#include <tuple>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "aa/cli/checks.hpp"
#include "aa/sim/scenario.hpp"
#include "bench_align.hpp"
#include "bench_envelope.hpp"
#include "bench_faults.hpp"
#include "bench_python.hpp"
#include "bench_rsl_map.hpp"
#include "bench_servo.hpp"
#include "bench_sim.hpp"
#include "bench_soak.hpp"

int main(int argc, char** argv) {
  CLI::App app{"aa-bench: figures for the README (speed of the simulator, later servo and alignment)"};
  app.require_subcommand(1);
  aa::bench::SimBenchOptions sim_options;
  auto* sim = app.add_subcommand("sim", "simulated seconds per wall second at a 1 kHz plant step");
  sim->add_option("--seconds", sim_options.simulated_s, "simulated seconds per repeat")
      ->check(aa::cli::finite_range(0.01, 7 * 86400.0));
  sim->add_option("--repeats", sim_options.repeats, "repeats (the median is reported)")->check(CLI::Range(1, 100));
  sim->add_option("--json", sim_options.json_path, "also write the figures as JSON");
  bool compare_python = false;
  aa::bench::PythonCompareOptions python_options;
  sim->add_flag("--compare-python", compare_python,
                "also time the paper's closed servo loop here and in python-control, side by side");
  sim->add_option("--python-seconds", python_options.simulated_s, "simulated seconds of that loop")
      ->check(aa::cli::finite_range(1.0, 3600.0));
  sim->add_option("--python", python_options.python, "the Python with python-control (default: the project's .venv)");
  aa::bench::ServoBenchOptions servo_options;
  auto* servo = app.add_subcommand("servo", "rest-to-rest moves: firmware vs textbook PID vs the paper's controllers");
  servo->add_option("--json", servo_options.json_path, "also write the results as JSON");
  servo->add_option("--cap", servo_options.baseline_cap_s, "simulated seconds a baseline gets to settle")
      ->check(aa::cli::finite_range(1.0, 86400.0));
  aa::bench::AlignBenchOptions align_options;
  auto* align = app.add_subcommand("align", "random slips realigned: firmware vs the paper's approach vs an oracle");
  align->add_option("--seeds", align_options.seeds, "runs per class for the firmware")->check(CLI::Range(1, 100000));
  align->add_option("--baseline-seeds", align_options.baseline_seeds, "runs per class for the paper's approach")
      ->check(CLI::Range(0, 100000));
  align->add_option("--noise", align_options.noise_db_rms, "RSL noise, dB rms")->check(aa::cli::finite_range(0.0, 10.0));
  align->add_option("--resolution", align_options.resolution_db, "RSL resolution, dB")->check(aa::cli::finite_range(0.001, 5.0));
  align->add_option("--json", align_options.json_path, "also write the results as JSON");
  align->add_option("--set", align_options.sets, "a scenario key for every run, e.g. --set antenna.far_sidelobes=f699");
  align->add_option("--class", align_options.only_class, "run one slip class only")
      ->check(CLI::IsMember({"in_lobe", "near", "gross"}));
  aa::bench::SoakBenchOptions soak_options;
  auto* soak = app.add_subcommand("soak", "hours of slips, rain, wind and power losses in one run: memory, outcomes, counters");
  soak->add_option("--hours", soak_options.hours, "simulated hours")->check(aa::cli::finite_range(0.1, 1000.0));
  soak->add_option("--seed", soak_options.seed, "seed of the disturbances and the world")->check(aa::cli::seed_range());
  soak->add_option("--json", soak_options.json_path, "also write every alignment and memory sample as JSON");
  soak->add_option("--trace", soak_options.trace_s, "FROM_S TO_S: print the firmware's alignment and fault events in this window")
      ->expected(2)
      ->check(aa::cli::finite_range(0.0, 3.6e6));
  aa::bench::FaultBenchOptions fault_options;
  auto* faults = app.add_subcommand("faults", "fault injection campaign: detection, latency, safe state, crashes and hangs");
  faults->add_option("--runs", fault_options.runs, "runs per fault kind (a quarter per phase)")->check(CLI::Range(1, 100000));
  faults->add_option("--seed", fault_options.seed, "seed of the draws")->check(aa::cli::seed_range());
  faults->add_option("--timeout", fault_options.run_timeout_s, "wall seconds before a run counts as hung")
      ->check(aa::cli::finite_range(0.1, 3600.0));
  faults->add_option("--json", fault_options.json_path, "also write every run as JSON");
  aa::bench::EnvelopeBenchOptions envelope_options;
  auto* envelope = app.add_subcommand("envelope", "Monte Carlo over the operating envelope: hops, readings, disturbances");
  envelope->add_option("--runs", envelope_options.runs, "runs per class")->check(CLI::Range(1, 1000000));
  envelope->add_option("--seed", envelope_options.seed, "base seed (run i of class c draws from seed, c, i)")
      ->check(aa::cli::seed_range());
  envelope->add_option("--class", envelope_options.only_class, "one class only")
      ->check(CLI::IsMember({"in_lobe", "near", "gross", "rain", "far_end", "wind", "power_loss"}));
  envelope->add_option("--jobs", envelope_options.jobs, "runs in parallel threads")->check(CLI::Range(1, 256));
  envelope->add_option("--json", envelope_options.json_path, "also write every run (with its aa-sim command) as JSON");
  envelope->add_option("--list-runs", envelope_options.list_path,
                       "write the runs as JSON lines (scenario, keys, aa-sim options) without running them ('-': stdout)");
  aa::bench::RslMapOptions map_options;
  auto* rsl_map = app.add_subcommand("rsl-map", "the true RSL over a grid of joint angles, as CSV (the map a path is drawn on)");
  rsl_map->add_option("scenario", map_options.scenario, "scenario TOML (default: the built-in default)")
      ->check(CLI::ExistingFile);
  rsl_map->add_option("--at-s", map_options.at_s, "the world's state at this simulated time, s")
      ->check(aa::cli::finite_range(0.0, 7 * 86400.0));
  std::vector<double> q1_range, q2_range;
  rsl_map->add_option("--q1-deg", q1_range, "horizontal joint range LO HI, deg")->expected(2)
      ->check(aa::cli::finite_range(-90.0, 90.0));
  rsl_map->add_option("--q2-deg", q2_range, "vertical joint range LO HI, deg")->expected(2)
      ->check(aa::cli::finite_range(-90.0, 90.0));
  rsl_map->add_option("--step-deg", map_options.step_deg, "grid step, deg")->check(aa::cli::finite_range(0.001, 10.0));
  rsl_map->add_option("--csv", map_options.csv_path, "output CSV ('-': stdout)");
  if (const auto code = aa::cli::parse(app, argc, argv, "aa-bench")) return *code;
  if (rsl_map->parsed()) {
    if (q1_range.size() == 2) std::tie(map_options.q1_lo_deg, map_options.q1_hi_deg) = std::pair{q1_range[0], q1_range[1]};
    if (q2_range.size() == 2) std::tie(map_options.q2_lo_deg, map_options.q2_hi_deg) = std::pair{q2_range[0], q2_range[1]};
    try {
      return aa::bench::run_rsl_map(map_options);
    } catch (const aa::sim::ScenarioError& e) {
      aa::cli::print_error("aa-bench", e.what());
      return 2;
    }
  }
  if (envelope->parsed()) return aa::bench::run_envelope_bench(envelope_options);
  if (soak->parsed()) return aa::bench::run_soak_bench(soak_options);
  if (faults->parsed()) return aa::bench::run_fault_bench(fault_options);
  if (align->parsed()) return aa::bench::run_align_bench(align_options);
  if (sim->parsed()) {
    const int code = aa::bench::run_sim_bench(sim_options);
    if (code != 0 || !compare_python) return code;
    python_options.repeats = std::min(sim_options.repeats, 3);
    return aa::bench::run_python_compare(python_options);
  }
  if (servo->parsed()) return aa::bench::run_servo_bench(servo_options);
  return 2;
}
