#include "bench_sim.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <fstream>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "aa/sil/firmware_host.hpp"
#include "aa/sim/scenario.hpp"
#include "aa/sim/world.hpp"

namespace aa::bench {
namespace {

// The event list of the second column: enough slips that a step rescanning
// every event would cost 10^5 comparisons (issue 10, item 15).
constexpr int kManyEvents = 100000;

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

// kManyEvents tiny slips, back and forth, spread over the run in no order.
std::vector<sim::Event> many_slips(double duration_s) {
  std::vector<sim::Event> events;
  for (int i = 0; i < kManyEvents; ++i) {
    sim::Event e;
    e.kind = sim::EventKind::slip;
    e.t_s = duration_s * static_cast<double>((i * 7919) % kManyEvents) / kManyEvents;
    e.az_deg = i % 2 == 0 ? 1e-4 : -1e-4;
    events.push_back(e);
  }
  return events;
}

struct Speeds {
  std::vector<double> speeds_x;      // simulated s per wall s, one per repeat
  std::vector<double> cpu_speeds_x;  // simulated s per CPU s of this thread: what a busy machine takes least from
  double checksum = 0.0;             // keeps the work observable
};

double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// The world alone, or with the firmware on its board (software in the loop:
// aa-sim's loop without its outputs; the telemetry frames are drained unread).
Speeds measure(const sim::ScenarioConfig& config, const SimBenchOptions& options, bool with_firmware) {
  Speeds out;
  for (int r = 0; r < options.repeats; ++r) {
    sim::World world(config);
    std::optional<sil::FirmwareHost> firmware;
    if (with_firmware) firmware.emplace(world, sil::firmware_config_for(config));
    const auto steps = static_cast<uint64_t>(options.simulated_s / config.sim.step_s);
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start_s = thread_cpu_s();
    if (firmware) {
      for (uint64_t i = 0; i < steps; ++i) {
        firmware->step();
      }
    } else {
      for (uint64_t i = 0; i < steps; ++i) world.step();
    }
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double cpu_s = thread_cpu_s() - cpu_start_s;
    out.checksum += world.truth().rsl_meas_dbm;
    out.speeds_x.push_back(options.simulated_s / wall_s);
    out.cpu_speeds_x.push_back(options.simulated_s / cpu_s);
  }
  return out;
}

}  // namespace

int run_sim_bench(const SimBenchOptions& options) {
  auto config = sim::parse_scenario(sim::default_scenario_toml(), "<built-in default>");
  config.sim.step_s = 0.001;
  config.sim.duration_s = options.simulated_s;
  auto crowded = config;
  const auto slips = many_slips(options.simulated_s);
  crowded.events.insert(crowded.events.end(), slips.begin(), slips.end());
  const Speeds plain = measure(config, options, false);
  const Speeds many = measure(crowded, options, false);
  const Speeds sil = measure(config, options, true);
  const double med = median(plain.speeds_x);
  const double med_many = median(many.speeds_x);
  const double med_sil = median(sil.speeds_x);
  const auto range = [](const std::vector<double>& v) {
    return std::to_string(static_cast<long>(*std::min_element(v.begin(), v.end()))) + " .. " +
           std::to_string(static_cast<long>(*std::max_element(v.begin(), v.end())));
  };
  std::printf("aa-bench sim: default scenario, 1 kHz step; world = plant, relay, kinematics, link, RSL sensor;\n"
              "  SIL = the world and the firmware on its board (aa-sim's loop without outputs)\n");
  std::printf("  %-28s %14s %14s %14s\n", "", "world", "world+1e5 slips", "SIL");
  std::printf("  %-28s %14s %14s %14s\n", "repeats x simulated s",
              (std::to_string(options.repeats) + " x " + std::to_string(static_cast<int>(options.simulated_s))).c_str(), "", "");
  std::printf("  %-28s %14.0f %14.0f %14.0f\n", "median sim s / wall s", med, med_many, med_sil);
  std::printf("  %-28s %14s %14s %14s\n", "range", range(plain.speeds_x).c_str(), range(many.speeds_x).c_str(),
              range(sil.speeds_x).c_str());
  std::printf("  %-28s %14.3f %14.3f %14.3f\n", "median us per step", 1e6 * config.sim.step_s / med,
              1e6 * config.sim.step_s / med_many, 1e6 * config.sim.step_s / med_sil);
  // CPU time: the wall figures fall with the machine's load (another job's
  // share of the cores); the thread's own CPU time much less.
  const double cpu_med = median(plain.cpu_speeds_x);
  const double cpu_med_many = median(many.cpu_speeds_x);
  const double cpu_med_sil = median(sil.cpu_speeds_x);
  std::printf("  %-28s %14.0f %14.0f %14.0f\n", "median sim s / CPU s", cpu_med, cpu_med_many, cpu_med_sil);
  std::printf("  %-28s %14s %14s %14s\n", "range (CPU)", range(plain.cpu_speeds_x).c_str(), range(many.cpu_speeds_x).c_str(),
              range(sil.cpu_speeds_x).c_str());
  std::printf("  %-28s %14s %14.2f\n", "slowdown by the events", "", med / med_many);
  std::printf("  (checksum %.3f)\n", plain.checksum + many.checksum + sil.checksum);
  if (options.json_path) {
    std::ofstream out(*options.json_path);
    out << nlohmann::json{{"step_s", config.sim.step_s}, {"simulated_s", options.simulated_s},
                          {"repeats", options.repeats}, {"speeds_x", plain.speeds_x}, {"median_speed_x", med},
                          {"extra_events", kManyEvents}, {"speeds_x_with_events", many.speeds_x},
                          {"median_speed_x_with_events", med_many}, {"speeds_x_sil", sil.speeds_x},
                          {"median_speed_x_sil", med_sil}, {"cpu_speeds_x", plain.cpu_speeds_x},
                          {"median_cpu_speed_x", cpu_med}, {"cpu_speeds_x_with_events", many.cpu_speeds_x},
                          {"median_cpu_speed_x_with_events", cpu_med_many}, {"cpu_speeds_x_sil", sil.cpu_speeds_x},
                          {"median_cpu_speed_x_sil", cpu_med_sil}}
               .dump(2)
        << '\n';
  }
  return 0;
}

}  // namespace aa::bench
