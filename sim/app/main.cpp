// aa-sim: runs a scenario on the simulated mount and link.
//   aa-sim [SCENARIO.toml] [--set key=value]... [--seed N] [--duration S]
//          [--realtime] [--lcm-url URL] [--log FILE] [--csv FILE] [--csv-hz N]
//          [--summary-json FILE] [--random-faults N] [--list-keys]
//          [--board sim|qemu] [--image FW_PIL_ELF] [--qemu PROGRAM] [--pil-corrupt-every N]
// Exit codes: 0 ran, 2 bad scenario or arguments, 1 other failure (a write
// error among them), 130 / 143 stopped by SIGINT / SIGTERM (outputs complete).
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "aa/cli/checks.hpp"
#include "aa/hal/channels.hpp"
#include "aa/hal_pil/wire.hpp"
#include "aa/plant/link_quality.hpp"
#include "aa/sil/alignment_metrics.hpp"
#include "aa/sil/config_refusal.hpp"
#include "aa/sil/firmware_host.hpp"
#include "aa/sil/settled_stop.hpp"
#include "aa/sim/fault_schedule.hpp"
#include "aa/sim/keys.hpp"
#include "aa/sim/open_loop_drive.hpp"
#include "aa/sim/printable.hpp"
#include "aa/sim/scenario.hpp"
#include "aa/sim/world.hpp"
#include "outputs.hpp"
#include "output_file.hpp"
#include "run_summary.hpp"
#include "stop_signal.hpp"
#include "timeline.hpp"

namespace {

struct Options {
  std::optional<std::string> scenario;
  std::vector<std::string> overrides;
  std::optional<std::string> seed;        // checked as sim.seed is
  std::optional<std::string> duration_s;  // checked as sim.duration_s is
  bool realtime = false;
  std::optional<std::string> lcm_url;
  std::optional<std::string> log_path;
  std::optional<std::string> csv_path;
  double csv_hz = 100.0;
  std::optional<std::string> summary_path;
  int random_faults = 0;
  bool list_keys = false;
  bool quiet = false;
  std::string board = "sim";                  // sim: the firmware in this process; qemu: on the Cortex-M4 image
  std::optional<std::string> image;           // fw-pil.elf (default: next to this build's aa-sim)
  std::string qemu = "qemu-system-arm";
  uint32_t pil_corrupt_every = 0;
  double armed_from_s = 0.0;                  // the alignment metrics' trigger counts from here
  std::optional<double> stop_settled_s;       // end once settled this long (aa-sim.md, "Ending a run when it settles")
  std::optional<double> events_end_s;         // when the events are over (default: the latest event's end)
};

// The end of the scenario's last event (its start for an instant one).
double events_end_s(const aa::sim::ScenarioConfig& config) {
  double end_s = 0.0;
  for (const auto& e : config.events) end_s = std::max(end_s, e.t_s + e.duration_s);
  return end_s;
}

// build/bin/aa-sim -> build/cortex-m4/fw-pil.elf, where the cortex-m4 preset puts it.
std::string default_pil_image() {
  std::error_code error;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", error);
  return (exe.parent_path().parent_path() / "cortex-m4" / "fw-pil.elf").string();
}

void print_keys() {
  for (const auto& k : aa::sim::list_keys()) {
    std::printf("%-34s %-12s %-11s %s\n", k.key.c_str(), k.default_text.c_str(), k.unit.c_str(), k.meaning.c_str());
  }
}

aa::sim::ScenarioConfig build_config(const Options& o) {
  auto config = o.scenario ? aa::sim::load_scenario_file(*o.scenario)
                           : aa::sim::parse_scenario(aa::sim::default_scenario_toml(), "<built-in default>");
  for (const auto& assignment : o.overrides) aa::sim::apply_override(config, assignment);
  if (o.seed) aa::sim::apply_value(config, "sim.seed", *o.seed, "--seed " + aa::sim::echo(*o.seed));
  if (o.duration_s) aa::sim::apply_value(config, "sim.duration_s", *o.duration_s, "--duration " + aa::sim::echo(*o.duration_s));
  // After the commissioning (the firmware stores its position 10 s at plan) until the end.
  constexpr double kFaultsFromS = 12.0;
  if (o.random_faults > 0 && config.sim.duration_s > kFaultsFromS) {
    const auto faults = aa::sim::random_fault_schedule(config.sim.seed, o.random_faults, kFaultsFromS, config.sim.duration_s);
    config.events.insert(config.events.end(), faults.begin(), faults.end());
  }
  aa::sim::validate(config);
  return config;
}

// The firmware's refusal, "key, key: reason", behind where the key set last
// of those came from, as the loader's own errors are.
std::string located_refusal(const aa::sim::ScenarioConfig& config, const std::string& refusal) {
  std::vector<std::string> keys;
  const std::string named = refusal.substr(0, refusal.find(": "));
  for (std::size_t from = 0; from <= named.size();) {
    const std::size_t comma = std::min(named.find(", ", from), named.size());
    keys.push_back(named.substr(from, comma - from));
    from = comma + 2;
  }
  return aa::sim::where_set_last(config, keys) + ": " + refusal;
}

// Divides a rate into a whole number of plant steps (at least one).
uint64_t steps_per_sample(double rate_hz, double step_s) {
  const double steps = 1.0 / (rate_hz * step_s);
  return steps < 1.0 ? 1 : static_cast<uint64_t>(steps + 0.5);
}

int run(const Options& o) {
  const auto config = build_config(o);
  aa::sim::World world(config);
  aa::sim::OpenLoopDrive open_loop(config.drives);
  // [[drive]] entries identify the plant open loop; otherwise the firmware runs.
  std::optional<aa::sil::FirmwareHost> firmware;
  if (!open_loop.active()) {
    if (o.board == "qemu") {
      aa::sil::FirmwareHost::Pil pil;
      pil.qemu.image = o.image ? *o.image : default_pil_image();
      pil.qemu.qemu = o.qemu;
      pil.corrupt_every = o.pil_corrupt_every;
      firmware.emplace(world, aa::sil::firmware_config_for(config), pil);
    } else {
      firmware.emplace(world, aa::sil::firmware_config_for(config));
    }
    // A configuration the firmware cannot serve is a bad scenario: the keys it came from, and why.
    if (!firmware->ok()) throw aa::sim::ScenarioError(located_refusal(config, aa::sil::scenario_refusal(firmware->init_error())));
  }

  const auto url = o.lcm_url ? o.lcm_url : (o.realtime ? std::optional<std::string>("") : std::nullopt);
  aa::sim::LcmSink lcm(url, o.log_path);
  if (firmware) {
    lcm.subscribe_raw(aa::hal::lcm_channel_name(aa::hal::Channel::command),
                      [&firmware](const uint8_t* data, std::size_t len) { firmware->send_bytes(data, len); });
  }
  std::optional<aa::sim::CsvWriter> csv;
  if (o.csv_path) csv.emplace(*o.csv_path);

  aa::sim::Timeline timeline(config, o.quiet ? nullptr : stdout);
  aa::sim::RunSummary summary(config);
  aa::sil::AlignmentMetrics metrics(1.0, o.armed_from_s);
  std::optional<aa::sil::SettledStop> settled;
  if (o.stop_settled_s && firmware) settled.emplace(o.armed_from_s, o.events_end_s.value_or(events_end_s(config)), *o.stop_settled_s);
  aa::plant::LinkQualityParams quality_params;
  quality_params.rx_threshold_dbm = config.link.rx_threshold_dbm;
  aa::plant::LinkQualityMonitor quality(quality_params, config.sim.seed + 17);
  const uint64_t telemetry_every = steps_per_sample(config.sim.telemetry_hz, world.step_s());
  const uint64_t link_every = steps_per_sample(1.0, world.step_s());
  const uint64_t csv_every = steps_per_sample(o.csv_hz, world.step_s());
  const auto total_steps = static_cast<uint64_t>(config.sim.duration_s / world.step_s() + 0.5);

  // Datagrams the LCM socket dropped reach the firmware as lost command
  // frames (its telemetry's commands_lost), once a second and at the end.
  uint64_t drops_reported = 0;
  const auto report_drops = [&] {
    const uint64_t drops = lcm.datagrams_dropped();
    if (firmware && drops > drops_reported) {
      firmware->board().commands().add_lost(static_cast<uint32_t>(std::min<uint64_t>(drops - drops_reported, UINT32_MAX)));
    }
    drops_reported = std::max(drops, drops_reported);
  };
  const auto wall_start = std::chrono::steady_clock::now();
  for (uint64_t i = 0; i <= total_steps; ++i) {
    if (i > 0) {
      lcm.poll();  // every step: each firmware tick sees every command that has arrived
      if (firmware && i % link_every == 0) report_drops();
      if (firmware) {
        firmware->step();
      } else {
        open_loop.apply(world);  // [[drive]] entries: the plant open loop, no firmware
        world.step();
      }
    }
    const auto& truth = world.truth();
    timeline.observe(truth);
    summary.observe(truth);
    if (i > 0) {
      if (const auto second = quality.step(world.step_s(), truth.rsl_true_dbm)) {
        if (lcm.enabled()) lcm.publish("AA_LINK_QUALITY", aa::sim::to_lcm(*second));
      }
    }
    if (firmware) {
      metrics.observe(world, *firmware);
      for (const auto& frame : firmware->telemetry()) {
        const char* channel = aa::hal::lcm_channel_name(static_cast<aa::hal::Channel>(frame.channel));
        lcm.publish_bytes(channel, static_cast<int64_t>(truth.t_s * 1e6 + 0.5), frame.bytes.data(), frame.bytes.size());
        timeline.observe_frame(truth.t_s, frame);
        summary.observe_frame(frame);
      }
    }
    if (lcm.enabled() && i % telemetry_every == 0) lcm.publish("AA_PLANT", aa::sim::to_lcm(truth));
    if (lcm.enabled() && i % link_every == 0) lcm.publish("AA_LINK", aa::sim::link_budget_record(world));
    if (csv && i % csv_every == 0) csv->write(truth);
    if (o.realtime && i % 10 == 0) {
      std::this_thread::sleep_until(wall_start + std::chrono::duration<double>(world.time_s()));
    }
    if (aa::sim::stop_signal() != 0) break;  // the tick is complete in every output
    if (settled && i > 0) {
      const aa::hal_pil::Probe probe = firmware->probe();
      if (settled->observe(truth.t_s, static_cast<aa::fw::AlignMode>(probe.align_mode),
                           (probe.flags & aa::hal_pil::kProbeRelookPending) != 0, firmware->powered())) {
        break;
      }
    }
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (csv) csv->close();
  lcm.close();
  summary.finish(world, wall_s);
  if (firmware) {
    report_drops();
    const auto& port = firmware->board().commands();
    // Under PIL this queue feeds the image's (never more than its room, so
    // the image loses none); frames still unread may wait on either end.
    const std::size_t unread = port.pending_frames() + (firmware->pil() != nullptr ? firmware->pil()->commands_queued() : 0);
    summary.set_command_losses(port.lost_frames(), unread, drops_reported);
    summary.set_alignment(metrics.finish(world, *firmware));
    if (aa::pil::PilLink* link = firmware->pil()) {
      link->read_status();
      summary.set_pil(link->stats());
    }
  }
  summary.set_quality(quality.flush());
  const int stopped_by = aa::sim::stop_signal();
  if (stopped_by != 0) summary.mark_interrupted();
  if (!o.quiet) summary.print(stdout);
  if (o.summary_path) summary.write_json(*o.summary_path);
  // The timeline and the printed summary are an output too (aa-sim > /dev/full).
  if (std::fflush(stdout) != 0 || std::ferror(stdout) != 0) aa::sim::throw_write_error("stdout", "the timeline", errno);
  return stopped_by != 0 ? 128 + stopped_by : 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"aa-sim: simulated microwave antenna mount, link and (later) firmware"};
  Options o;
  app.add_option("scenario", o.scenario, "scenario file (TOML); without it the built-in default runs")
      ->check(CLI::ExistingFile);
  app.add_option("--set", o.overrides, "override a scenario key, e.g. --set antenna.diameter_m=0.6");
  app.add_option("--seed", o.seed, "seed of every random process (overrides sim.seed, same range)");
  app.add_option("--duration", o.duration_s, "simulated seconds (overrides sim.duration_s, same range)");
  app.add_flag("--realtime", o.realtime, "pace the world at wall-clock speed (for lcm-spy)");
  app.add_option("--lcm-url", o.lcm_url, "publish live on this LCM URL (default with --realtime: LCM's default)");
  app.add_option("--log", o.log_path, "write an LCM log file");
  app.add_option("--csv", o.csv_path, "write a CSV file");
  app.add_option("--csv-hz", o.csv_hz, "CSV sample rate [Hz]")->check(aa::cli::finite_range(0.01, 100000.0));
  app.add_option("--summary-json", o.summary_path, "write the run summary as JSON");
  app.add_option("--random-faults", o.random_faults, "inject N faults of random kinds at random times after 12 s (seeded)")
      ->check(CLI::Range(0, 10000));
  app.add_flag("--list-keys", o.list_keys, "list every scenario key: key, default, unit, meaning");
  app.add_flag("-q,--quiet", o.quiet, "print nothing but errors");
  app.add_option("--board", o.board, "sim: the firmware in this process (software in the loop); qemu: the Cortex-M4 image "
                                     "under qemu-system-arm, over a UART link (processor in the loop, docs/pil.md)")
      ->check(CLI::IsMember({"sim", "qemu"}));
  app.add_option("--image", o.image, "with --board qemu: the firmware image (default: build/cortex-m4/fw-pil.elf)");
  app.add_option("--qemu", o.qemu, "with --board qemu: the QEMU program");
  app.add_option("--pil-corrupt-every", o.pil_corrupt_every, "with --board qemu: damage every Nth tick request (0: none)")
      ->check(CLI::Range(0u, 1000000u));
  app.add_option("--armed-from", o.armed_from_s, "alignment metrics: the trigger is the first departure from monitor at or "
                                               "after this time, s (earlier ones are early_triggers; default 0)")
      ->check(aa::cli::finite_range(0.0, 1e9));
  app.add_option("--stop-settled", o.stop_settled_s, "end the run once the supervisor, triggered, has rested this long, s, "
                                                     "powered and past --events-end (aa-bench envelope's early end)")
      ->check(aa::cli::finite_range(0.0, 1e9));
  app.add_option("--events-end", o.events_end_s, "with --stop-settled: when the events are over, s (default: the latest "
                                                 "event's t_s + duration_s)")
      ->check(aa::cli::finite_range(0.0, 1e9));
  if (const auto code = aa::cli::parse(app, argc, argv, "aa-sim")) return *code;
  if (o.list_keys) {
    print_keys();
    return 0;
  }
  aa::sim::install_stop_handlers();
  try {
    return run(o);
  } catch (const aa::sim::ScenarioError& e) {
    aa::cli::print_error("aa-sim", e.what());
    return 2;
  } catch (const aa::sim::ArgumentError& e) {
    aa::cli::print_error("aa-sim", e.what());
    return 2;
  } catch (const std::exception& e) {
    aa::cli::print_error("aa-sim", e.what());
    return 1;
  }
}
