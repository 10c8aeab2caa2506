#include "bench_faults.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aa/hal/channels.hpp"
#include "aa/sil/firmware_host.hpp"
#include "aa/sim/fault_schedule.hpp"
#include "aamsg/fault_event_t.hpp"

namespace aa::bench {
namespace {

using sim::FaultMode;
using sim::FaultType;

constexpr double kDisturbAtS = 12.0;   // after the firmware has stored its commissioned position
constexpr double kBudgetS = 60.0;      // simulated time a run may take
constexpr double kAfterDetectS = 2.0;  // watched after the detection (a late hard stop or hot switch)
constexpr double kPhaseWaitS = 15.0;   // a phase not reached this long after the disturbance: inject anyway
constexpr double kMsToS = 0.001;
constexpr double kTickS = 0.001;

// The firmware as the campaign's scenario configures it: the rules and bounds come from it.
const fw::FirmwareConfig& firmware_config() {
  static const fw::FirmwareConfig config = sil::firmware_config_for(sim::parse_scenario("", "aa-bench faults"));
  return config;
}

enum class Phase : uint8_t { monitor, peak, acquire, go_to };
constexpr std::array<Phase, 4> kPhases = {Phase::monitor, Phase::peak, Phase::acquire, Phase::go_to};

const char* phase_name(Phase p) {
  switch (p) {
    case Phase::monitor: return "monitor";
    case Phase::peak: return "peak";
    case Phase::acquire: return "acquire";
    case Phase::go_to: return "goto";
  }
  return "?";
}

constexpr std::array<FaultType, 7> kKinds = {FaultType::stall,      FaultType::encoder,    FaultType::limit_switch,
                                             FaultType::relay,      FaultType::rsl_sensor, FaultType::brownout,
                                             FaultType::overrun};

// The firmware fault (aamsg.fault_event_t KIND_*) that must answer an
// injection. A frozen encoder under drive is the stall rule's (no counts):
// without current sensing it is indistinguishable from a jam.
int8_t expected_kind(FaultType type, FaultMode mode) {
  switch (type) {
    case FaultType::stall: return aamsg::fault_event_t::KIND_STALL;
    case FaultType::encoder: return mode == FaultMode::frozen ? aamsg::fault_event_t::KIND_STALL : aamsg::fault_event_t::KIND_ENCODER;
    case FaultType::limit_switch: return aamsg::fault_event_t::KIND_LIMIT;
    case FaultType::relay: return aamsg::fault_event_t::KIND_RELAY;
    case FaultType::rsl_sensor: return aamsg::fault_event_t::KIND_RSL_SENSOR;
    case FaultType::brownout: return aamsg::fault_event_t::KIND_BROWNOUT;
    case FaultType::overrun: return mode == FaultMode::hang ? aamsg::fault_event_t::KIND_WATCHDOG : aamsg::fault_event_t::KIND_OVERRUN;
  }
  return -1;
}

// The documented detection bound (docs/faults.md), from the moment the fault
// can be seen, s, from the firmware's configuration; one extra tick for where
// in the tick the plant changed.
double bound_s(FaultType type, FaultMode mode) {
  const fw::FaultMonitor::Config& f = firmware_config().faults;
  const fw::RelaySwitch::Config& relay = firmware_config().relay;
  switch (type) {
    case FaultType::stall: return 2 * f.stall_window_ms * kMsToS + kTickS;
    case FaultType::encoder:
      if (mode == FaultMode::jump) return 2 * kTickS;
      return 2 * (mode == FaultMode::frozen ? f.stall_window_ms : f.direction_window_ms) * kMsToS + kTickS;
    case FaultType::limit_switch: return 2 * kTickS;
    case FaultType::relay:
      return (std::max(relay.operate_ms, relay.release_ms) + relay.bounce_ms + relay.settle_margin_ms) * kMsToS + 2 * kTickS;
    case FaultType::rsl_sensor: {
      // + one ODU sample (10 ms) and one RSL task period (10 ms)
      const uint32_t ms = mode == FaultMode::stuck  ? f.rsl_stuck_ms
                          : mode == FaultMode::rail ? f.rsl_invalid_ms
                                                    : firmware_config().rsl.stale_ms + f.rsl_invalid_ms;
      return ms * kMsToS + 0.020;
    }
    case FaultType::brownout: return 2 * kTickS;
    case FaultType::overrun:
      return mode == FaultMode::hang ? hal_sim::SimWatchdog::kTimeoutTicks * kTickS + 2 * kTickS : (f.overrun_ticks + 1) * kTickS;
  }
  return 0.0;
}

// Whether the fault stops the drive (everything but the RSL sensor).
bool stops_motion(FaultType type) { return type != FaultType::rsl_sensor; }

struct Spec {
  sim::Event fault;          // t_s is set when it is injected
  Phase phase = Phase::monitor;
  uint64_t seed = 1;
  double delay_s = 0.0;      // after the phase began
  double slip_deg[2] = {0.0, 0.0};
  double goto_deg[2] = {0.0, 0.0};
};

// What a run reports to the parent (plain data over a pipe).
struct Result {
  bool injected = false;
  bool phase_reached = true;   // false: the supervisor never went there (injected at kPhaseWaitS)
  double inject_s = 0.0;
  int8_t mode_at_inject = -1;  // the supervisor's AlignMode
  bool exercised = false;      // the fault could be seen (drive on the axis, a coil change, ...)
  double observable_s = 0.0;
  bool detected = false;
  double latency_s = 0.0;      // observable to detected
  bool safe = true;            // drive off (and, for motion faults, the brake acting) 0.1 s after the detection
  uint32_t raised_mask = 0;    // every kind the firmware raised after the injection
  int hard_stops = 0;
  int hot_switches = 0;
  double end_s = 0.0;
  bool out_of_budget = false;  // the sim-time budget ran out before any outcome: a hang in sim time
};

Spec draw(std::size_t kind, int run, uint64_t seed) {
  std::mt19937_64 rng(seed * 1000003u + kind * 7919u + static_cast<uint64_t>(run) * 104729u + 17u);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Spec s;
  s.phase = kPhases[static_cast<std::size_t>(run) % kPhases.size()];
  s.seed = rng() % 1000000u + 1u;
  s.fault = sim::random_fault(kKinds[kind], 0.0, kBudgetS, rng);
  const double direction = 2.0 * std::numbers::pi * u(rng);
  const double slip = s.phase == Phase::peak ? 0.7 + 0.5 * u(rng) : 6.0 + 6.0 * u(rng);  // in the lobe; gross
  s.slip_deg[0] = slip * std::cos(direction);
  s.slip_deg[1] = slip * std::sin(direction);
  s.goto_deg[0] = (u(rng) < 0.5 ? -1.0 : 1.0) * (5.0 + 20.0 * u(rng));
  s.goto_deg[1] = (u(rng) < 0.5 ? -1.0 : 1.0) * (2.0 + 8.0 * u(rng));
  const double window_s[] = {2.5, 1.5, 4.0, 1.3};  // how far into the phase the injection may come
  s.delay_s = (s.phase == Phase::go_to ? 0.2 : 0.0) + window_s[static_cast<std::size_t>(s.phase)] * u(rng);
  return s;
}

void send_goto(sil::FirmwareHost& host, double q1_deg, double q2_deg, int32_t seq) {
  sim::CommandEntry e;
  e.kind = sim::CommandKind::go_to;
  e.q1_deg = q1_deg;
  e.q2_deg = q2_deg;
  host.send(sil::to_command(e, seq));
}

Result simulate(const Spec& s) {
  const FaultType type = s.fault.fault;
  const FaultMode fault_mode = s.fault.mode;
  auto config = sim::parse_scenario("", "aa-bench faults");
  config.sim.seed = s.seed;
  config.sim.duration_s = kBudgetS;
  if (s.phase == Phase::peak || s.phase == Phase::acquire) {
    sim::Event slip;
    slip.kind = sim::EventKind::slip;
    slip.t_s = kDisturbAtS;
    slip.az_deg = s.slip_deg[0];
    slip.el_deg = s.slip_deg[1];
    config.events.push_back(slip);
  }
  sim::World world(config);
  sil::FirmwareHost host(world, firmware_config());
  const int8_t expected = expected_kind(type, fault_mode);
  Result r;
  double phase_start_s = s.phase == Phase::monitor ? kDisturbAtS + 0.5 : -1.0;
  double detected_s = -1.0;
  double exercise_goto_s = -1.0;
  double drive_since_s = -1.0;  // the faulted axis has had drive >= 3 V since
  double last_drive_start_s = -1.0;
  bool coil_at_inject = false;
  bool checked_safe = false;
  while (world.time_s() < kBudgetS) {
    const std::vector<hal_sim::Frame>& frames = host.step();
    const double now = world.time_s();
    const sim::PlantTruth& t = world.truth();
    for (const auto& frame : frames) {
      if (frame.channel != static_cast<uint8_t>(hal::Channel::fault_event) || !r.injected) continue;
      aamsg::fault_event_t e;
      if (e.decode(frame.bytes.data(), 0, static_cast<int>(frame.bytes.size())) < 0 || !e.raised) continue;
      r.raised_mask |= 1u << static_cast<uint32_t>(e.kind);
      if (e.kind == expected && detected_s < 0) detected_s = static_cast<double>(e.utime) / 1e6;
    }
    const fw::AlignMode mode = host.firmware().alignment().mode();
    if (phase_start_s < 0) {
      if (s.phase == Phase::go_to && now >= kDisturbAtS) {
        send_goto(host, s.goto_deg[0], s.goto_deg[1], 1);
        phase_start_s = now;
      }
      if ((s.phase == Phase::peak && mode == fw::AlignMode::peak) || (s.phase == Phase::acquire && mode == fw::AlignMode::acquire)) {
        phase_start_s = now;
      } else if (now >= kDisturbAtS + kPhaseWaitS) {
        r.phase_reached = false;
        phase_start_s = now - s.delay_s;  // now, in whatever mode the supervisor is
      }
    }
    if (!r.injected && phase_start_s >= 0 && now >= phase_start_s + s.delay_s) {
      sim::Event e = s.fault;
      e.t_s = now;
      host.inject(e);
      r.injected = true;
      r.inject_s = now;
      r.mode_at_inject = static_cast<int8_t>(mode);
      coil_at_inject = t.relay_coil;
      // A fault that needs motion to show waits for the next move: while monitoring an operator
      // move half a second later; otherwise one 3 s later if the alignment has not exposed it.
      exercise_goto_s = now + (s.phase == Phase::monitor ? 0.5 : 3.0);
      continue;
    }
    if (!r.injected) continue;
    if (exercise_goto_s >= 0 && now >= exercise_goto_s && !r.exercised) {
      send_goto(host, world.truth().q_deg[0] + 2.0, world.truth().q_deg[1] + 1.0, 2);
      exercise_goto_s = -1.0;
    }
    if (!r.exercised) {
      // When the fault could first be noticed (the plant changed during the step that ended now).
      const bool drive_rule = type == FaultType::stall || (type == FaultType::encoder && fault_mode != FaultMode::jump);
      double seen_s = r.inject_s;
      if (drive_rule) {
        // The rules judge whole windows of drive >= 3 V: seen once one such window has passed.
        const fw::FaultMonitor::Config& f = firmware_config().faults;
        if (std::abs(t.motor_voltage_v[s.fault.axis]) * 1000.0 < f.stall_drive_mv) drive_since_s = -1.0;
        else if (drive_since_s < 0) drive_since_s = last_drive_start_s = now - world.step_s();
        const bool direction_rule = type == FaultType::encoder && fault_mode == FaultMode::reversed;
        const double window_s = (direction_rule ? f.direction_window_ms : f.stall_window_ms) * kMsToS;
        seen_s = drive_since_s >= 0 && now - drive_since_s >= window_s ? std::max(drive_since_s, r.inject_s) : -1.0;
      }
      if (type == FaultType::relay && fault_mode == FaultMode::welded) seen_s = t.relay_coil != coil_at_inject ? now - world.step_s() : -1.0;
      if (type == FaultType::brownout) seen_s = now >= r.inject_s + s.fault.duration_s - 1e-9 ? r.inject_s + s.fault.duration_s : -1.0;
      // Detected before a whole window passed: seen from the start of the drive that exposed it.
      if (seen_s < 0 && detected_s >= 0) seen_s = drive_rule ? std::max(last_drive_start_s, r.inject_s) : r.inject_s;
      r.exercised = seen_s >= 0;
      r.observable_s = seen_s;
    }
    if (detected_s >= 0 && !checked_safe && now >= detected_s + 0.1) {
      checked_safe = true;
      const bool drive_off = t.drive_v == 0.0;
      r.safe = stops_motion(type) ? drive_off && t.brake_engaged : mode == fw::AlignMode::fault;
    }
    if (detected_s >= 0 && now >= detected_s + kAfterDetectS) break;
    if (!r.exercised && now >= r.inject_s + std::min(s.fault.duration_s, 15.0)) break;  // never seen: nothing to judge
    if (r.exercised && detected_s < 0 && now >= r.observable_s + 10.0) break;       // missed
  }
  r.out_of_budget = world.time_s() >= kBudgetS;
  r.detected = detected_s >= 0;
  r.latency_s = r.detected ? detected_s - (r.exercised ? r.observable_s : r.inject_s) : 0.0;
  r.hard_stops = world.truth().hard_stop_contacts;
  r.hot_switches = world.truth().hot_switches;
  r.end_s = world.time_s();
  return r;
}

enum class Outcome : uint8_t { ran, crashed, hung };

// Runs one simulation in a child process: a crash (signal, abort) or a hang
// (no result within timeout_s of wall time, or the sim-time budget used up
// without an outcome) is caught here, not fatal.
Outcome run_isolated(const Spec& spec, double timeout_s, Result& result) {
  int fds[2];
  if (pipe(fds) != 0) return Outcome::crashed;
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    return Outcome::crashed;
  }
  if (pid == 0) {
    close(fds[0]);
    const Result r = simulate(spec);
    const ssize_t n = write(fds[1], &r, sizeof r);
    _exit(n == static_cast<ssize_t>(sizeof r) ? 0 : 3);
  }
  close(fds[1]);
  pollfd p{fds[0], POLLIN, 0};
  const int ready = poll(&p, 1, static_cast<int>(timeout_s * 1000.0));
  Outcome outcome = Outcome::crashed;
  if (ready == 0) {
    kill(pid, SIGKILL);
    outcome = Outcome::hung;
  } else if (read(fds[0], &result, sizeof result) == static_cast<ssize_t>(sizeof result)) {
    outcome = Outcome::ran;
  }
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (outcome == Outcome::ran && !(WIFEXITED(status) && WEXITSTATUS(status) == 0)) outcome = Outcome::crashed;
  if (outcome == Outcome::ran && result.out_of_budget) outcome = Outcome::hung;
  return outcome;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::lround(p * static_cast<double>(v.size() - 1)))];
}

// The figures of a set of runs (a kind, or one mode of it).
struct Tally {
  std::string name;
  int runs = 0, seen = 0, detected = 0, in_bound = 0, unsafe = 0, stops = 0, hot = 0, crashed = 0, hung = 0;
  double bound_s = 0.0;  // the largest of the runs'
  std::vector<double> latencies_s;

  void add(Outcome outcome, const Result& r, double run_bound_s) {
    ++runs;
    bound_s = std::max(bound_s, run_bound_s);
    crashed += outcome == Outcome::crashed ? 1 : 0;
    hung += outcome == Outcome::hung ? 1 : 0;
    if (outcome != Outcome::ran) return;
    seen += r.exercised ? 1 : 0;
    detected += r.exercised && r.detected ? 1 : 0;
    in_bound += r.exercised && r.detected && r.latency_s <= run_bound_s + 1e-9 ? 1 : 0;
    unsafe += r.detected && !r.safe ? 1 : 0;
    stops += r.hard_stops;
    hot += r.hot_switches;
    if (r.exercised && r.detected) latencies_s.push_back(r.latency_s);
  }
  bool good() const { return in_bound == seen && unsafe == 0 && stops == 0 && hot == 0 && crashed == 0 && hung == 0; }
  double median_ms() const { return 1000.0 * percentile(latencies_s, 0.5); }
  double max_ms() const { return latencies_s.empty() ? NAN : 1000.0 * *std::max_element(latencies_s.begin(), latencies_s.end()); }

  void print() const {
    std::printf("%-17s %5d %5d %8.1f%% %7.1f%% %9.1f %9.1f %9.1f %6d %5d %4d %5d %4d\n", name.c_str(), runs, seen,
                100.0 * detected / std::max(1, seen), 100.0 * in_bound / std::max(1, seen), median_ms(), max_ms(),
                1000.0 * bound_s, unsafe, stops, hot, crashed, hung);
  }
  nlohmann::ordered_json json() const {
    return {{"kind", name}, {"runs", runs}, {"exercised", seen}, {"detected", detected}, {"within_bound", in_bound},
            {"median_latency_ms", median_ms()}, {"max_latency_ms", max_ms()}, {"bound_ms", 1000.0 * bound_s},
            {"unsafe", unsafe}, {"hard_stop_contacts", stops}, {"hot_switches", hot}, {"crashed", crashed}, {"hung", hung}};
  }
};

nlohmann::ordered_json run_json(const Spec& spec, Outcome outcome, const Result& r, double bound) {
  const bool slipped = spec.phase == Phase::peak || spec.phase == Phase::acquire;
  nlohmann::ordered_json j = {
      {"kind", sim::fault_type_name(spec.fault.fault)}, {"mode", sim::fault_mode_name(spec.fault.mode)},
      {"axis", spec.fault.axis}, {"phase", phase_name(spec.phase)}, {"seed", spec.seed},
      {"slip_deg", slipped ? nlohmann::json{spec.slip_deg[0], spec.slip_deg[1]} : nlohmann::json(nullptr)},
      {"goto_deg", spec.phase == Phase::go_to ? nlohmann::json{spec.goto_deg[0], spec.goto_deg[1]} : nlohmann::json(nullptr)},
      {"duration_s", spec.fault.duration_s},
      {"outcome", outcome == Outcome::ran ? "ran" : outcome == Outcome::hung ? "hung" : "crashed"}};
  if (outcome == Outcome::ran) {
    j.update({{"injected_s", r.inject_s}, {"phase_reached", r.phase_reached},
              {"mode_at_injection", fw::align_mode_name(r.mode_at_inject)},
              {"exercised", r.exercised}, {"detected", r.detected}, {"latency_s", r.latency_s}, {"bound_s", bound},
              {"safe", r.safe}, {"raised_mask", r.raised_mask}, {"hard_stop_contacts", r.hard_stops},
              {"hot_switches", r.hot_switches}, {"end_s", r.end_s}});
  }
  return j;
}

}  // namespace

int run_fault_bench(const FaultBenchOptions& o) {
  std::printf("aa-bench faults: %d runs per fault kind (seed %llu), injected at a random time in monitor, peak, acquire and\n"
              "goto (a quarter each); latency from the moment the fault can be seen (docs/faults.md) to the firmware's event\n",
              o.runs, static_cast<unsigned long long>(o.seed));
  std::printf("%-17s %5s %5s %9s %8s %9s %9s %9s %6s %5s %4s %5s %4s\n", "kind", "runs", "seen", "detected", "in_bound",
              "median_ms", "max_ms", "bound_ms", "unsafe", "stops", "hot", "crash", "hung");
  nlohmann::ordered_json runs_json = nlohmann::json::array();
  nlohmann::ordered_json rows = nlohmann::json::array();
  bool all_good = true;
  for (std::size_t kind = 0; kind < kKinds.size(); ++kind) {
    Tally total;
    total.name = sim::fault_type_name(kKinds[kind]);
    std::vector<Tally> by_mode;
    for (int run = 0; run < o.runs; ++run) {
      const Spec spec = draw(kind, run, o.seed);
      Result r;
      const Outcome outcome = run_isolated(spec, o.run_timeout_s, r);
      const double bound = bound_s(spec.fault.fault, spec.fault.mode);
      total.add(outcome, r, bound);
      if (spec.fault.mode != FaultMode::none) {
        const std::string name = "  " + std::string(sim::fault_mode_name(spec.fault.mode));
        auto it = std::find_if(by_mode.begin(), by_mode.end(), [&](const Tally& t) { return t.name == name; });
        if (it == by_mode.end()) {
          by_mode.emplace_back();
          by_mode.back().name = name;
          it = by_mode.end() - 1;
        }
        it->add(outcome, r, bound);
      }
      runs_json.push_back(run_json(spec, outcome, r, bound));
    }
    all_good = all_good && total.good();
    total.print();
    rows.push_back(total.json());
    for (const Tally& t : by_mode) t.print();
  }
  std::printf("(seen: the fault could be noticed before the run ended: a whole rule window (200 ms stall, 100 ms\n"
              " direction) of drive >= 3 V on the faulted axis for stall and encoder frozen/reversed, a coil change for a\n"
              " welded relay, the supply back for a brownout, at once otherwise; detected and in_bound are shares of\n"
              " the seen runs; bound_ms: the documented bound of the mode, the largest of its modes for a kind)\n");
  if (o.json_path) {
    std::ofstream out(*o.json_path);
    out << nlohmann::ordered_json{{"summary", rows}, {"runs", runs_json}}.dump(2) << '\n';
  }
  return all_good ? 0 : 1;
}

}  // namespace aa::bench
