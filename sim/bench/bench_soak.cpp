#include "bench_soak.hpp"
#include "heap_counter.hpp"


#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aa/fw/align_types.hpp"
#include "aa/hal/channels.hpp"
#include "aa/plant/link_quality.hpp"
#include "aa/sil/alignment_metrics.hpp"
#include "aa/sil/firmware_host.hpp"
#include "aa/sil/service_ledger.hpp"
#include "aa/sim/fault_schedule.hpp"
#include "aamsg/align_event_t.hpp"
#include "aamsg/command_t.hpp"
#include "aamsg/fault_event_t.hpp"

namespace aa::bench {
namespace {

constexpr const char* kKindNames[] = {"slip", "drift", "wind", "rain", "power_loss", "fault"};  // by sim::EventKind
constexpr int kFaultTypes = 7;                // sim::FaultType stall .. overrun
constexpr double kOperatorCheckS = 600.0;     // the NOC looks at the mount's faults this often
constexpr double kFaultHoldS = 5.0;           // a transient fault's own hold after its cause (1 s) and the boot hold, with room
constexpr double kControllerOutageBoundS = 60.0;  // a 99.99 % link has 53 min a year; the controller may take one of them a day
constexpr double kFirstEventS = 600.0;  // the commissioned position is stored by then
constexpr double kBaseBoundDeg = 20.0;  // the base's total offset stays within this, inside the soft limits

// One firmware frame of the --trace window, told with the truth beside it.
void trace_frame(const sim::World& world, const hal_sim::Frame& frame) {
  const auto len = static_cast<int>(frame.bytes.size());
  const double t_s = world.time_s();
  const double loss_db = sil::pointing_loss_db(world);
  if (frame.channel == static_cast<uint8_t>(hal::Channel::align_event)) {
    aamsg::align_event_t e;
    if (e.decode(frame.bytes.data(), 0, len) < 0) return;
    std::printf("%10.3f s  align: %s -> %s: %s   [reading %.1f dBm, true %.1f dBm, pointing loss %.2f dB, q %.3f %.3f deg]\n", t_s,
                fw::align_mode_name(e.from_mode), fw::align_mode_name(e.to_mode), e.reason.c_str(), e.rsl_cdbm / 100.0,
                world.truth().rsl_true_dbm, loss_db, e.q_mdeg[0] / 1000.0, e.q_mdeg[1] / 1000.0);
  } else if (frame.channel == static_cast<uint8_t>(hal::Channel::fault_event)) {
    aamsg::fault_event_t e;
    if (e.decode(frame.bytes.data(), 0, len) < 0) return;
    std::printf("%10.3f s  FAULT %s %s\n", t_s, e.reason.c_str(), e.raised ? "raised" : "cleared");
  }
}

// The disturbances of a stormy day and more, drawn with their own generator.
std::vector<sim::Event> draw_events(double duration_s, uint64_t seed, double hpbw_deg) {
  std::mt19937_64 rng(seed * 104729u + 7u);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  const auto exponential = [&](double mean_s) { return -mean_s * std::log(1.0 - unit(rng)); };
  std::vector<sim::Event> events;
  // Events of one kind at random times: gaps of min_gap_s plus an exponential of mean_gap_s.
  const auto schedule = [&](sim::EventKind kind, double min_gap_s, double mean_gap_s, const auto& fill) {
    for (double t = kFirstEventS + exponential(mean_gap_s); t < duration_s; t += min_gap_s + exponential(mean_gap_s)) {
      sim::Event e;
      e.kind = kind;
      e.t_s = t;
      fill(e);
      events.push_back(e);
    }
  };
  double base_az = 0.0;
  double base_el = 0.0;
  schedule(sim::EventKind::slip, 300.0, 2400.0, [&](sim::Event& e) {
    const double klass = unit(rng);
    const double magnitude = klass < 0.6 ? uniform(0.0, hpbw_deg) : klass < 0.9 ? uniform(1.0, 5.0) : uniform(5.0, 20.0);
    const double phi = uniform(0.0, 2.0 * std::numbers::pi);
    e.az_deg = magnitude * std::cos(phi);
    e.el_deg = magnitude * std::sin(phi);
    // Towards the middle when a slip would take the base past the bound.
    if (std::abs(base_az + e.az_deg) > kBaseBoundDeg) e.az_deg = -e.az_deg;
    if (std::abs(base_el + e.el_deg) > kBaseBoundDeg) e.el_deg = -e.el_deg;
    base_az += e.az_deg;
    base_el += e.el_deg;
  });
  schedule(sim::EventKind::rain, 3600.0, 3 * 3600.0, [&](sim::Event& e) {
    e.rate_mm_h = uniform(5.0, 80.0);
    e.duration_s = uniform(600.0, 3600.0);
    e.ramp_s = 300.0;
  });
  schedule(sim::EventKind::wind, 3600.0, 3 * 3600.0, [&](sim::Event& e) {
    e.amplitude_deg = uniform(0.05, hpbw_deg / 4);
    e.frequency_hz = uniform(0.5, 1.5);
    e.direction_deg = uniform(0.0, 90.0);
    e.gust_amplitude_deg = uniform(0.05, 0.3);
    e.gust_rate_per_min = 2.0;
    e.duration_s = uniform(1800.0, 5400.0);
  });
  schedule(sim::EventKind::power_loss, 600.0, 6 * 3600.0, [&](sim::Event& e) { e.duration_s = uniform(0.5, 60.0); });
  // A part that breaks stays broken for 1-10 min (a reset, a loose connector), then works again.
  schedule(sim::EventKind::fault, 600.0, 3600.0, [&](sim::Event& e) {
    const auto type = static_cast<sim::FaultType>(std::uniform_int_distribution<int>(0, kFaultTypes - 1)(rng));
    e = sim::random_fault(type, e.t_s, uniform(60.0, 600.0), rng);
  });
  std::sort(events.begin(), events.end(), [](const sim::Event& a, const sim::Event& b) { return a.t_s < b.t_s; });
  return events;
}

// One excursion of the supervisor out of monitor, until it is back or settled elsewhere.
// (Fixed size: the bench's own records must not grow the heap it measures.)
struct Episode {
  double start_s = 0.0;
  double end_s = -1.0;       // < 0: still open
  uint32_t modes_seen = 0;   // bit per AlignMode it went through
  int transitions = 0;
  const char* outcome = "";  // a static string
};

struct MemorySample {
  double hour = 0.0;
  std::size_t heap_in_use_bytes = 0;
  std::size_t rss_bytes = 0;
};

MemorySample sample_memory(double hour) {
  MemorySample m;
  m.hour = hour;
  m.heap_in_use_bytes = heap_live_bytes();
  long pages = 0;
  long resident = 0;
  if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  m.rss_bytes = static_cast<std::size_t>(resident) * 4096u;
  return m;
}

bool saw(const Episode& e, fw::AlignMode m) { return (e.modes_seen >> static_cast<int>(m) & 1u) != 0; }

const char* outcome_of(const Episode& e, fw::AlignMode ended_in, bool power_lost) {
  if (power_lost) return "power_loss";
  if (ended_in == fw::AlignMode::parked) return "parked";
  if (ended_in == fw::AlignMode::fault) return "fault";
  if (ended_in != fw::AlignMode::monitor) return fw::align_mode_name(ended_in);
  if (saw(e, fw::AlignMode::peak)) return "aligned";
  return "fade";  // verify found both sides alike, or the level moved
}

std::string modes_of(const Episode& e) {
  std::string out;
  for (int m = 0; m < 8; ++m) {
    if (saw(e, static_cast<fw::AlignMode>(m))) out += (out.empty() ? "" : ",") + std::string(fw::align_mode_name(static_cast<fw::AlignMode>(m)));
  }
  return out;
}

// Per kind of cause: how many, the longest fault mode after it, and the time
// from its end (no cause left) to aligned service.
void print_causes(const sil::ServiceLedger& ledger, double now_s) {
  std::map<std::string, std::vector<const sil::CauseRecord*>> by_label;
  for (const sil::CauseRecord& r : ledger.causes()) by_label[r.label].push_back(&r);
  std::printf("back in service (from the cause's end to aligned, loss <= %.0f dB):\n", sil::ServiceLedger::kAlignedLossDb);
  for (const auto& [label, records] : by_label) {
    std::vector<double> service_s;
    double outlast_s = 0.0;
    int pending = 0;
    for (const sil::CauseRecord* r : records) {
      if (r->clear_s < 0.0) {
        ++pending;
        continue;
      }
      outlast_s = std::max(outlast_s, r->fault_outlast_s(now_s));
      if (r->service_s >= 0.0) {
        service_s.push_back(r->service_s - r->clear_s);
      } else {
        ++pending;
      }
    }
    std::sort(service_s.begin(), service_s.end());
    std::printf("  %-18s %2zu: fault mode after it at most %6.1f s; service after", label.c_str(), records.size(), outlast_s);
    if (service_s.empty()) {
      std::printf(" -");
    } else {
      std::printf(" median %.1f s, worst %.1f s", service_s[service_s.size() / 2], service_s.back());
    }
    std::printf("%s\n", pending > 0 ? (" (" + std::to_string(pending) + " not yet at the end)").c_str() : "");
  }
}

nlohmann::ordered_json causes_json(const sil::ServiceLedger& ledger) {
  nlohmann::ordered_json out = nlohmann::json::array();
  for (const sil::CauseRecord& r : ledger.causes()) {
    out.push_back({{"cause", r.label}, {"start_s", r.start_s}, {"end_s", r.end_s}, {"clear_s", r.clear_s},
                   {"out_of_fault_s", r.out_of_fault_s}, {"service_s", r.service_s}});
  }
  return out;
}

}  // namespace

int run_soak_bench(const SoakBenchOptions& o) {
  auto config = sim::parse_scenario("", "aa-bench soak");
  config.sim.seed = o.seed;
  config.sim.duration_s = o.hours * 3600.0;
  sim::World probe(config);
  config.events = draw_events(config.sim.duration_s, o.seed, probe.antenna().hpbw_deg());
  std::map<std::string, int> drawn;
  for (const sim::Event& e : config.events) {
    const bool fault = e.kind == sim::EventKind::fault;
    ++drawn[fault ? std::string("fault/") + sim::fault_type_name(e.fault) : kKindNames[static_cast<int>(e.kind)]];
  }

  sim::World world(config);
  sil::FirmwareHost host(world, sil::firmware_config_for(config));
  plant::LinkQualityParams quality_params;
  quality_params.rx_threshold_dbm = config.link.rx_threshold_dbm;
  plant::LinkQualityMonitor quality(quality_params, config.sim.seed + 17);

  std::vector<Episode> episodes;
  std::vector<MemorySample> memory;
  episodes.reserve(static_cast<std::size_t>(o.hours * 200) + 16);  // no run comes near 200 an hour
  memory.reserve(static_cast<std::size_t>(std::max(24.0, o.hours)) + 2);
  fw::AlignMode previous = fw::AlignMode::monitor;
  bool was_off = false;
  uint64_t firmware_switches = 0;   // the relay transfers the firmware made, summed over its lives
  uint64_t coil_drops = 0;          // power losses with the coil energized: the relay falls back on its own
  uint64_t alignments_counted = 0;  // the supervisor's own count, summed over its lives
  uint32_t max_tick_work_us = 0;
  const double sample_every_s = std::min(3600.0, config.sim.duration_s / 24.0);  // at least 24 memory samples
  double next_sample_s = sample_every_s;
  // The firmware's own counters start again at every restart (power loss,
  // watchdog): the last values of each life are summed.
  uint32_t life_switches = 0;
  uint32_t life_alignments = 0;
  int restarts_seen = 0;
  const auto end_life = [&] {
    firmware_switches += life_switches;
    alignments_counted += life_alignments;
    life_switches = life_alignments = 0;
  };
  int clear_faults_sent = 0;
  int32_t next_seq = 1;
  double next_check_s = kOperatorCheckS;
  const auto close_episode = [&](fw::AlignMode ended_in, bool power_lost) {
    Episode& e = episodes.back();
    e.end_s = world.time_s();
    e.outcome = outcome_of(e, ended_in, power_lost);
  };
  double mispointed_s = 0.0;          // pointing loss over 1 dB
  double mispointing_outage_s = 0.0;  // below the receiver threshold only because of the pointing loss
  // Every cause that stops the service: a part broken for a while, the supply lost.
  sil::ServiceLedger ledger;
  for (const sim::Event& e : config.events) {
    if (e.kind == sim::EventKind::fault) ledger.add_cause(std::string("fault/") + sim::fault_type_name(e.fault), e.t_s, e.t_s + e.duration_s);
    if (e.kind == sim::EventKind::power_loss) ledger.add_cause("power_loss", e.t_s, e.t_s + e.duration_s);
  }
  sil::HarmMeter harm;
  const auto wall_start = std::chrono::steady_clock::now();

  const bool tracing = o.trace_s.size() == 2;
  memory.push_back(sample_memory(0.0));
  while (world.time_s() < config.sim.duration_s) {
    const bool coil_before = world.truth().relay_coil;
    const std::vector<hal_sim::Frame>& frames = host.step();
    if (tracing && world.time_s() >= o.trace_s[0] && world.time_s() <= o.trace_s[1]) {
      for (const hal_sim::Frame& frame : frames) trace_frame(world, frame);
    }
    // Before this step's operator look: the hours fall on looks, and a
    // CLEAR_FAULT waiting in the command queue for the next command cycle is
    // no leak.
    if (world.time_s() >= next_sample_s) {
      memory.push_back(sample_memory(next_sample_s / 3600.0));
      next_sample_s += sample_every_s;
    }
    (void)quality.step(world.step_s(), world.truth().rsl_true_dbm);
    // The service, not the bookkeeping: time mispointed, and time the link
    // was down that a mount on its peak would have kept up.
    const double loss_db = sil::pointing_loss_db(world);
    if (loss_db > 1.0) mispointed_s += world.step_s();
    const double rsl_dbm = world.truth().rsl_true_dbm;
    const bool down = rsl_dbm < config.link.rx_threshold_dbm;
    if (down && rsl_dbm + loss_db >= config.link.rx_threshold_dbm) mispointing_outage_s += world.step_s();
    const bool off = !host.powered();
    {
      const fw::AlignMode mode = off ? fw::AlignMode::monitor : host.firmware().alignment().mode();
      harm.observe(world, mode);
      sil::ServiceSample sample;
      sample.t_s = world.time_s();
      sample.step_s = world.step_s();
      sample.pointing_loss_db = loss_db;
      sample.threshold_dbm = config.link.rx_threshold_dbm;
      sample.rsl_dbm = rsl_dbm;
      // The counterfactual costs a pattern evaluation: only when it can matter.
      sample.hold_rsl_dbm = down ? world.rsl_at_joints_dbm(harm.q_hold_deg(0), harm.q_hold_deg(1)) : rsl_dbm;
      sample.supervisor_idle = off || mode == fw::AlignMode::monitor || mode == fw::AlignMode::parked || mode == fw::AlignMode::fault;
      sample.in_fault = off || mode == fw::AlignMode::fault;
      sample.awaiting_look = !off && (host.firmware().faults().active() & fw::kLatchedFaults) != 0;
      ledger.observe(sample);
    }
    if ((off && !was_off) || host.restarts() != restarts_seen) {
      // The processor stopped (supply lost, or reset by the watchdog): the coil falls back.
      if (coil_before) ++coil_drops;
      if (previous != fw::AlignMode::monitor && !episodes.empty() && episodes.back().end_s < 0) {
        close_episode(previous, true);
      }
      if (host.restarts() != restarts_seen || !off) end_life();
      restarts_seen = host.restarts();
      previous = fw::AlignMode::monitor;  // a cold start begins in monitor
    }
    was_off = off;
    if (!off) {
      const fw::Firmware& f = host.firmware();
      life_switches = f.relay().switches();
      life_alignments = f.alignment().status().alignments;
      max_tick_work_us = std::max(max_tick_work_us, f.scheduler().max_tick_us());
      // Latched faults wait for the operator: CLEAR_FAULT at each look (refused while the cause persists).
      if (world.time_s() >= next_check_s) {
        next_check_s += kOperatorCheckS;
        // (The first look always sends one, refused with nothing latched, so
        // the command path's one-off allocations fall before the memory is judged.)
        if (f.faults().active() != 0 || clear_faults_sent == 0) {
          aamsg::command_t clear{};
          clear.seq = next_seq++;
          clear.kind = aamsg::command_t::KIND_CLEAR_FAULT;
          host.send(clear);
          ++clear_faults_sent;
        }
      }
    }
    if (!off) {
      const fw::AlignMode mode = host.firmware().alignment().mode();
      if (mode != previous) {
        const bool open = !episodes.empty() && episodes.back().end_s < 0;
        const bool aligning = mode == fw::AlignMode::verify || mode == fw::AlignMode::peak || mode == fw::AlignMode::acquire;
        if (!open && aligning) episodes.push_back({world.time_s(), -1.0, 0u, 0, ""});
        if (!episodes.empty() && episodes.back().end_s < 0) {
          Episode& e = episodes.back();
          e.modes_seen |= 1u << static_cast<int>(mode);
          ++e.transitions;
          if (mode == fw::AlignMode::monitor || mode == fw::AlignMode::parked || mode == fw::AlignMode::fault) {
            close_episode(mode, false);
          }
        }
        previous = mode;
      }
    }
  }
  end_life();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const plant::G826Counts g826 = quality.flush();
  const int64_t seconds_fed = quality.counters().seconds();

  // Outcomes and durations.
  std::map<std::string, std::size_t> outcomes;
  double longest_s = 0.0;
  int open_at_end = 0;
  for (const Episode& e : episodes) {
    if (e.end_s < 0) {
      ++open_at_end;
      continue;
    }
    ++outcomes[e.outcome];
    longest_s = std::max(longest_s, e.end_s - e.start_s);
  }
  // An episode may be open at the end only if it began within one search budget of it.
  const double budget_s = sil::firmware_config_for(config).align.search_budget_s + 60.0;
  const bool open_ok = open_at_end == 0 || (open_at_end == 1 && config.sim.duration_s - episodes.back().start_s < budget_s);

  // Cross-checks.
  const sim::PlantTruth& truth = world.truth();
  struct Check {
    std::string what;
    bool ok;
  };
  // A leak grows with time; one-off allocations (first use of a path) settle
  // early. So: growth over the second half of the run.
  const MemorySample& half = memory[memory.size() / 2];
  const long heap_growth = static_cast<long>(memory.back().heap_in_use_bytes) - static_cast<long>(half.heap_in_use_bytes);
  const long rss_growth = static_cast<long>(memory.back().rss_bytes) - static_cast<long>(half.rss_bytes);
  // The day ends aligned unless a cause remains: a fault still active, the
  // power off, a slip too recent for a search to have ended, or wind still
  // swaying the mount (its loss at the last instant is the sway's).
  double last_slip_s = -1e300;
  bool windy_at_end = false;
  for (const sim::Event& e : config.events) {
    if (e.kind == sim::EventKind::slip) last_slip_s = std::max(last_slip_s, e.t_s);
    if (e.kind == sim::EventKind::wind && e.t_s + e.duration_s > config.sim.duration_s) windy_at_end = true;
  }
  const double end_loss_db = sil::pointing_loss_db(world);
  const bool cause_remains = !host.powered() || host.firmware().faults().active() != 0 ||
                             config.sim.duration_s - last_slip_s < budget_s || windy_at_end;
  const double outlast_s = ledger.worst_fault_outlast_s(world.time_s());
  const std::vector<Check> checks = {
      {"no heap growth over the second half of the run", heap_growth <= 0},
      {"every alignment ended in a defined outcome (none open but one begun within a search budget of the end)", open_ok},
      {"no episode longer than the search budget", longest_s <= budget_s},
      {"plant coil changes = firmware switches + coil drops at power loss or reset",
       static_cast<uint64_t>(truth.relay_coil_changes) == firmware_switches + coil_drops},
      {"the supervisor's alignment count = alignments observed", alignments_counted == episodes.size()},
      {"zero hot switches", truth.hot_switches == 0},
      {"zero hard-stop contacts", truth.hard_stop_contacts == 0},
      {"G.826: available + unavailable seconds = seconds counted", g826.available_s + g826.uas == seconds_fed},
      {"G.826: SES <= ES", g826.ses <= g826.es},
      // The service (issue 11).
      {"the day ends aligned (pointing loss at most 0.5 dB) unless a cause remains", end_loss_db <= 0.5 || cause_remains},
      {"no fault mode outlasts its cause by more than one operator look (10 min)", outlast_s <= kOperatorCheckS + kFaultHoldS},
      {"the controller's outage at most 60 s in the day", ledger.controller_outage_s() <= kControllerOutageBoundS},
  };

  std::printf("aa-bench soak: %.1f simulated hours, seed %llu, %.0f s wall (%.0fx real time)\n", o.hours,
              static_cast<unsigned long long>(o.seed), wall_s, config.sim.duration_s / wall_s);
  std::printf("disturbances:");
  for (const auto& [kind, n] : drawn) std::printf(" %s %d", kind.c_str(), n);
  std::printf("\nalignments: %zu episodes;", episodes.size());
  for (const auto& [outcome, n] : outcomes) std::printf(" %s %zu", outcome.c_str(), n);
  std::printf("; open at end %d; longest %.1f s\n", open_at_end, longest_s);
  std::printf("faults: %d restarts (%d by the watchdog), %d CLEAR_FAULT sent by the operator's 10-min look\n",
              host.restarts(), host.watchdog_resets(), clear_faults_sent);
  std::printf("relay: %d plant transfers (%d requests held by a weld, %d transfers after one) of %d coil changes, "
              "%llu by the firmware, %llu coil drops at power loss or reset; hot switches %d; hard-stop contacts %d\n",
              truth.relay_transfers, truth.relay_transfers_refused_by_weld, truth.relay_transfers_after_weld,
              truth.relay_coil_changes,
              static_cast<unsigned long long>(firmware_switches),
              static_cast<unsigned long long>(coil_drops), truth.hot_switches, truth.hard_stop_contacts);
  std::printf("G.826: ES %lld  SES %lld  BBE %lld  UAS %lld  available %lld of %lld s\n", static_cast<long long>(g826.es),
              static_cast<long long>(g826.ses), static_cast<long long>(g826.bbe), static_cast<long long>(g826.uas),
              static_cast<long long>(g826.available_s), static_cast<long long>(seconds_fed));
  std::printf("service: pointing loss over 1 dB for %.0f s; link down only for the pointing loss %.0f s; "
              "at the end %.2f dB%s\n",
              mispointed_s, mispointing_outage_s, end_loss_db, cause_remains ? " (a cause remains)" : "");
  std::printf("controller: link down %.1f s by its doing (%.1f s by its own motion, the rest idle with no cause left); "
              "latched faults waited %.0f s for the operator's look\n",
              ledger.controller_outage_s(), ledger.self_inflicted_s(), ledger.awaiting_look_s());
  print_causes(ledger, world.time_s());
  std::printf("firmware worst tick work %u us (on this host, OS preemption included)\n", max_tick_work_us);
  std::printf("memory (hour: heap in use, RSS):");
  const std::size_t every = std::max<std::size_t>(1, memory.size() / 6);
  for (std::size_t i = 0; i < memory.size(); ++i) {
    if (i % every != 0 && i + 1 != memory.size()) continue;
    std::printf("  %.1f h: %zu B, %zu kB", memory[i].hour, memory[i].heap_in_use_bytes, memory[i].rss_bytes / 1024);
  }
  std::printf("\n");
  std::printf("growth from hour %.1f to the end: heap %ld B, RSS %ld kB\n", half.hour, heap_growth, rss_growth / 1024);
  std::printf("at the end: pointing error %.3f deg, RSL %.1f dBm (plan %.1f dBm), supervisor in %s\n",
              truth.pointing_error_deg, truth.rsl_true_dbm, world.link().nominal_rsl_dbm(),
              fw::align_mode_name(host.firmware().alignment().mode()));
  bool all_ok = true;
  for (const Check& c : checks) {
    std::printf("  [%s] %s\n", c.ok ? "ok" : "FAIL", c.what.c_str());
    all_ok = all_ok && c.ok;
  }
  if (o.json_path) {
    nlohmann::ordered_json runs = nlohmann::json::array();
    for (const Episode& e : episodes) {
      runs.push_back({{"start_s", e.start_s}, {"end_s", e.end_s}, {"modes", modes_of(e)}, {"transitions", e.transitions},
                      {"outcome", e.outcome}});
    }
    nlohmann::ordered_json events = nlohmann::json::array();
    for (const sim::Event& e : config.events) {
      events.push_back({{"kind", kKindNames[static_cast<int>(e.kind)]}, {"t_s", e.t_s}, {"duration_s", e.duration_s},
                        {"az_deg", e.az_deg}, {"el_deg", e.el_deg}, {"rate_mm_h", e.rate_mm_h}, {"amplitude_deg", e.amplitude_deg}});
    }
    nlohmann::ordered_json mem = nlohmann::json::array();
    for (const MemorySample& m : memory) mem.push_back({{"hour", m.hour}, {"heap_in_use_bytes", m.heap_in_use_bytes}, {"rss_bytes", m.rss_bytes}});
    nlohmann::ordered_json checks_json = nlohmann::json::array();
    for (const Check& c : checks) checks_json.push_back({{"check", c.what}, {"ok", c.ok}});
    std::ofstream out(*o.json_path);
    out << nlohmann::ordered_json{{"hours", o.hours}, {"seed", o.seed}, {"events", events}, {"episodes", runs}, {"memory", mem},
                                  {"service", {{"mispointed_s", mispointed_s}, {"mispointing_outage_s", mispointing_outage_s},
                                               {"end_loss_db", end_loss_db}, {"cause_remains", cause_remains},
                                               {"controller_outage_s", ledger.controller_outage_s()},
                                               {"self_inflicted_s", ledger.self_inflicted_s()},
                                               {"awaiting_look_s", ledger.awaiting_look_s()},
                                               {"worst_fault_outlast_s", outlast_s},
                                               {"relay_operations", truth.relay_transfers}}},
                                  {"causes", causes_json(ledger)},
                                  {"checks", checks_json}}.dump(2) << '\n';
  }
  return all_ok ? 0 : 1;
}

}  // namespace aa::bench
