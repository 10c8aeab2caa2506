// RelaySwitch against a mock HAL that records time-stamped events: a clock the
// test advances, a relay (coil writes recorded; the contact transfers after a
// break delay, a make time and bounce gaps, or can weld, never make or be
// forced), encoders fed by a simple motor model (or a forced rate), and every
// drive command the gate lets through. Every test ends by checking the
// invariants the rig tracks on each tick: no contact change (break, make or
// bounce) while the bridge is not coasting, no coil write without coast_ms of
// coast before it, no drive while the contact read differs from selected().
#include "aa/fw/relay_switch.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <vector>

#include "aa/hal_testing/fakes.hpp"

namespace {

namespace hal = aa::hal;
using aa::fw::DriveCommand;
using aa::fw::RelaySwitch;
using Config = RelaySwitch::Config;
using Fault = RelaySwitch::Fault;
using RequestResult = RelaySwitch::RequestResult;
using State = RelaySwitch::State;
using hal::Axis;
using hal::DriveMode;
using hal::RelayContact;

// At the default 1 kHz a tick is a millisecond: these are both.
const Config kDefaults{};
constexpr uint32_t kRamp = 20;
constexpr uint32_t kStopWindow = 50;
constexpr uint32_t kStopTimeout = 500;
constexpr uint32_t kCoast = 2;
constexpr uint32_t kOperate = 7;
constexpr uint32_t kRelease = 3;
constexpr uint32_t kBounce = 1;
constexpr uint32_t kMargin = 5;
constexpr uint32_t kStableReads = 3;
constexpr uint32_t kDwell = 200;
constexpr double kStopRateCountsPerTick = 0.1;  // 100 counts/s

constexpr DriveCommand kCoastCmd{DriveMode::coast, 0};
constexpr DriveCommand kBrakeCmd{DriveMode::brake, 0};
constexpr DriveCommand kFullForward{DriveMode::forward, hal::kDutyFullQ15};

DriveCommand forward(uint16_t duty) { return {DriveMode::forward, duty}; }
DriveCommand reverse(uint16_t duty) { return {DriveMode::reverse, duty}; }
bool coasting(const DriveCommand& c) { return c.mode == DriveMode::coast; }
RelayContact contact_of(Axis axis) { return axis == Axis::q2 ? RelayContact::vertical : RelayContact::horizontal; }

using MockClock = aa::hal_testing::FakeClock;

struct CoilEvent {
  uint32_t t;
  bool energized;
  bool changed;  // differs from the coil state before
};

// The relay as the firmware sees it through the HAL, timed in ticks of the clock.
class MockRelay final : public hal::RelayCoil, public hal::RelayContactSense {
 public:
  struct Timing {
    uint32_t break_ticks = 1;    // coil change until the closed contact opens
    uint32_t operate_ticks = 5;  // coil on until NO makes (datasheet max: 7)
    uint32_t release_ticks = 2;  // coil off until NC makes (max: 3)
    uint32_t bounce_gaps = 1;    // after the make: open on odd ticks, 2 x gaps ticks long
  };

  explicit MockRelay(const MockClock& clock) : clock_(clock) {}

  void set_energized(bool energized) override {
    const bool changed = energized != coil_;
    if (changed) {
      from_ = peek();
      coil_ = energized;
      changed_at_ = clock_.now;
      if (next_timing) timing = next_timing();
    }
    events.push_back({clock_.now, energized, changed});
  }

  RelayContact read_contact() override { return peek(); }

  // The contact now, without counting as a read.
  RelayContact peek() const {
    if (forced) return *forced;
    if (welded_) return welded_contact_;
    const RelayContact to = coil_ ? RelayContact::vertical : RelayContact::horizontal;
    if (from_ == to) return to;
    const uint32_t dt = clock_.now - changed_at_;
    if (dt < timing.break_ticks) return from_;
    if (never_makes) return RelayContact::open;
    const uint32_t make = coil_ ? timing.operate_ticks : timing.release_ticks;
    if (dt < make) return RelayContact::open;
    const uint32_t bouncing = dt - make;
    if (bouncing < 2 * timing.bounce_gaps && bouncing % 2 == 1) return RelayContact::open;
    return to;
  }

  // The contact closed now stays closed whatever the coil does.
  void weld() {
    welded_contact_ = peek();
    welded_ = true;
  }
  void unweld() {
    from_ = welded_contact_;
    welded_ = false;
  }
  bool coil() const { return coil_; }
  std::vector<CoilEvent> changes() const {
    std::vector<CoilEvent> out;
    std::copy_if(events.begin(), events.end(), std::back_inserter(out), [](const CoilEvent& e) { return e.changed; });
    return out;
  }

  Timing timing;
  std::function<Timing()> next_timing;  // drawn at each coil change when set
  bool never_makes = false;             // open coil or burnt contact: breaks, never makes
  std::optional<RelayContact> forced;   // overrides everything: a dropped or stray contact
  std::vector<CoilEvent> events;

 private:
  const MockClock& clock_;
  bool coil_ = false;
  RelayContact from_ = RelayContact::horizontal;
  uint32_t changed_at_ = 0;
  bool welded_ = false;
  RelayContact welded_contact_ = RelayContact::horizontal;
};

// Counts from a position in counts (double), wrapping like a hardware counter.
class MockEncoders final : public hal::QuadratureEncoders {
 public:
  hal::Status read_counts(Axis axis, int32_t& counts) override {
    const std::size_t i = hal::index(axis);
    ++reads[i];
    if (status[i] != hal::Status::ok) return status[i];
    counts = static_cast<int32_t>(static_cast<uint32_t>(static_cast<int64_t>(std::floor(position[i]))));
    return hal::Status::ok;
  }
  std::array<double, 2> position{};
  std::array<hal::Status, 2> status{hal::Status::ok, hal::Status::ok};
  std::array<int, 2> reads{};
};

// First-order motors in counts per tick: the connected one follows the bridge,
// the other coasts. forced: an outside torque (wind, gravity) holds the rate.
struct Motors {
  static constexpr double kFullRate = 6.0;  // counts/tick at full duty (6000 counts/s)
  static constexpr double kDriveTau = 50.0;
  static constexpr double kBrakeTau = 20.0;
  static constexpr double kCoastTau = 200.0;

  void step(RelayContact contact, const DriveCommand& out, MockEncoders& enc) {
    for (Axis axis : {Axis::q1, Axis::q2}) {
      const std::size_t i = hal::index(axis);
      if (!forced[i]) {
        const bool connected = contact == contact_of(axis);
        const double duty = out.duty_q15 / static_cast<double>(hal::kDutyFullQ15);
        if (connected && out.mode == DriveMode::forward) {
          rate[i] += (kFullRate * duty - rate[i]) / kDriveTau;
        } else if (connected && out.mode == DriveMode::reverse) {
          rate[i] += (-kFullRate * duty - rate[i]) / kDriveTau;
        } else if (connected && out.mode == DriveMode::brake) {
          rate[i] -= rate[i] / kBrakeTau;
        } else {
          rate[i] -= rate[i] / kCoastTau;
        }
      }
      enc.position[i] += rate[i];
    }
  }
  std::array<double, 2> rate{};
  std::array<bool, 2> forced{};
};

struct Sample {
  uint32_t t;
  DriveCommand requested;
  DriveCommand out;
  RelayContact contact;  // as read in this tick
  State state;           // after the tick
  Axis selected;         // after the tick
  double rate_q[2];      // motor rates during the tick, counts/tick
};

class Rig {
 public:
  explicit Rig(const Config& config = kDefaults) : config_(config) {}

  hal::Status init() { return sw.init(config_); }

  DriveCommand tick(DriveCommand requested = kCoastCmd) {
    const uint32_t t = clock.now;
    const RelayContact before = relay.peek();
    const std::size_t coil_events_before = relay.events.size();
    const DriveCommand out = sw.update(requested);
    log.push_back({t, requested, out, before, sw.state(), sw.selected(), {motors.rate[0], motors.rate[1]}});

    if (relay.events.size() != coil_events_before && !coast_for(t, coast_ticks())) ++coil_write_under_drive;
    if (!coasting(out) && before != contact_of(sw.selected())) ++drive_on_wrong_contact;

    motors.step(before, out, encoders);
    ++clock.now;
    // The contact moved during this tick's step: it broke or made with out applied.
    if (relay.peek() != before && !coasting(out)) ++hot_switches;
    return out;
  }

  void run(uint32_t ticks, DriveCommand requested = kCoastCmd) {
    for (uint32_t i = 0; i < ticks; ++i) tick(requested);
  }

  // Ticks until done() holds after a tick, at most max_ticks; true if it did.
  bool run_until(const std::function<bool()>& done, uint32_t max_ticks, DriveCommand requested = kCoastCmd) {
    for (uint32_t i = 0; i < max_ticks; ++i) {
      tick(requested);
      if (done()) return true;
    }
    return false;
  }
  bool run_until_ready(uint32_t max_ticks = 2000, DriveCommand requested = kCoastCmd) {
    return run_until([this] { return sw.ready(); }, max_ticks, requested);
  }
  bool run_until_state(State state, uint32_t max_ticks = 2000, DriveCommand requested = kCoastCmd) {
    return run_until([this, state] { return sw.state() == state; }, max_ticks, requested);
  }

  // The outputs of ticks t - ticks .. t were all coast.
  bool coast_for(uint32_t t, uint32_t ticks) const {
    for (auto it = log.rbegin(); it != log.rend() && t - it->t <= ticks; ++it) {
      if (!coasting(it->out)) return false;
    }
    return log.size() > ticks;
  }

  const Sample& at(uint32_t t) const {
    const auto it = std::find_if(log.begin(), log.end(), [t](const Sample& s) { return s.t == t; });
    EXPECT_NE(it, log.end()) << "no sample at t=" << t;
    return *it;
  }

  // First sample at or after t that satisfies pred.
  std::optional<Sample> first_from(uint32_t t, const std::function<bool(const Sample&)>& pred) const {
    for (const Sample& s : log) {
      if (s.t >= t && pred(s)) return s;
    }
    return std::nullopt;
  }

  std::optional<CoilEvent> first_change_from(uint32_t t) const {
    for (const CoilEvent& e : relay.changes()) {
      if (e.t >= t) return e;
    }
    return std::nullopt;
  }

  void expect_invariants() const {
    EXPECT_EQ(hot_switches, 0) << "a contact broke or made while the bridge was not coasting";
    EXPECT_EQ(coil_write_under_drive, 0) << "a coil write without coast_ms of coast before it";
    EXPECT_EQ(drive_on_wrong_contact, 0) << "drive let through while the contact read != selected()";
  }

  uint32_t coast_ticks() const { return (config_.coast_ms * config_.tick_hz + 999) / 1000; }

  MockClock clock;
  MockRelay relay{clock};
  MockEncoders encoders;
  Motors motors;
  RelaySwitch sw{relay, relay, encoders};
  std::vector<Sample> log;
  int hot_switches = 0;
  int coil_write_under_drive = 0;
  int drive_on_wrong_contact = 0;

 private:
  Config config_;
};

// ---- Configuration ----------------------------------------------------------

TEST(RelaySwitchConfig, DefaultsAreTheDocumentedValues) {
  EXPECT_EQ(kDefaults.tick_hz, 1000u);
  EXPECT_EQ(kDefaults.ramp_ms, kRamp);
  EXPECT_EQ(kDefaults.stop_rate_counts_per_s, 100u);
  EXPECT_EQ(kDefaults.stop_window_ms, kStopWindow);
  EXPECT_EQ(kDefaults.stop_timeout_ms, kStopTimeout);
  EXPECT_EQ(kDefaults.coast_ms, kCoast);
  EXPECT_EQ(kDefaults.operate_ms, kOperate);
  EXPECT_EQ(kDefaults.release_ms, kRelease);
  EXPECT_EQ(kDefaults.bounce_ms, kBounce);
  EXPECT_EQ(kDefaults.settle_margin_ms, kMargin);
  EXPECT_EQ(kDefaults.stable_reads, kStableReads);
  EXPECT_EQ(kDefaults.min_dwell_ms, kDwell);
  Rig rig;
  EXPECT_EQ(rig.init(), hal::Status::ok);
}

TEST(RelaySwitchConfig, NonsenseIsRejectedAndNothingIsTouched) {
  const std::vector<std::pair<const char*, std::function<void(Config&)>>> cases = {
      {"tick_hz 0", [](Config& c) { c.tick_hz = 0; }},
      {"tick_hz 99", [](Config& c) { c.tick_hz = 99; }},
      {"tick_hz 100001", [](Config& c) { c.tick_hz = 100'001; }},
      {"ramp_ms 0", [](Config& c) { c.ramp_ms = 0; }},
      {"ramp_ms 60001", [](Config& c) { c.ramp_ms = 60'001; }},
      {"coast_ms 0", [](Config& c) { c.coast_ms = 0; }},
      {"operate_ms 0", [](Config& c) { c.operate_ms = 0; }},
      {"release_ms 0", [](Config& c) { c.release_ms = 0; }},
      {"bounce_ms 60001", [](Config& c) { c.bounce_ms = 60'001; }},
      {"stop_window_ms 0", [](Config& c) { c.stop_window_ms = 0; }},
      {"stop_timeout < window", [](Config& c) { c.stop_timeout_ms = c.stop_window_ms - 1; }},
      {"threshold rounds to 0 counts", [](Config& c) { c.stop_rate_counts_per_s = 19; }},
      {"stop rate absurd", [](Config& c) { c.stop_rate_counts_per_s = 10'000'001; }},
      {"stable_reads 0", [](Config& c) { c.stable_reads = 0; }},
      {"stable_reads beyond the margin", [](Config& c) { c.stable_reads = kMargin + 2; }},
      {"min_dwell_ms 60001", [](Config& c) { c.min_dwell_ms = 60'001; }},
  };
  for (const auto& [name, mutate] : cases) {
    SCOPED_TRACE(name);
    Config config = kDefaults;
    mutate(config);
    Rig rig(config);
    EXPECT_EQ(rig.init(), hal::Status::out_of_range);
    EXPECT_EQ(rig.sw.state(), State::unconfigured);
    EXPECT_EQ(rig.sw.request(Axis::q2), RequestResult::refused);
    rig.run(100, kFullForward);
    EXPECT_TRUE(std::all_of(rig.log.begin(), rig.log.end(), [](const Sample& s) { return coasting(s.out); }));
    EXPECT_TRUE(rig.relay.events.empty());
    EXPECT_EQ(rig.encoders.reads[0] + rig.encoders.reads[1], 0);
    // A fixed config is still accepted afterwards.
    EXPECT_EQ(rig.sw.init(kDefaults), hal::Status::ok);
  }
}

TEST(RelaySwitchConfig, EdgeValuesAreAccepted) {
  Config config = kDefaults;
  config.stop_rate_counts_per_s = 20;  // exactly 1 count per 50 ms
  config.stable_reads = kMargin + 1;
  config.bounce_ms = 0;
  config.settle_margin_ms = 0;
  config.stable_reads = 1;
  config.min_dwell_ms = 0;
  Rig rig(config);
  EXPECT_EQ(rig.init(), hal::Status::ok);
  EXPECT_TRUE(rig.run_until_ready());
  rig.expect_invariants();
}

TEST(RelaySwitchConfig, SecondInitIsRefused) {
  Rig rig;
  ASSERT_EQ(rig.init(), hal::Status::ok);
  ASSERT_TRUE(rig.run_until_ready());
  Config other = kDefaults;
  other.min_dwell_ms = 0;
  EXPECT_EQ(rig.sw.init(other), hal::Status::out_of_range);
  EXPECT_TRUE(rig.sw.ready());
  EXPECT_EQ(rig.relay.events.size(), 1u);
}

// ---- Start-up ---------------------------------------------------------------

TEST(RelaySwitchStartup, CoastsThenRestsTheCoilThenVerifiesNc) {
  Rig rig;
  EXPECT_EQ(rig.sw.update(kFullForward), kCoastCmd);  // before init: coast, nothing read
  EXPECT_TRUE(rig.relay.events.empty());
  ASSERT_EQ(rig.init(), hal::Status::ok);
  EXPECT_EQ(rig.sw.state(), State::starting);
  ASSERT_TRUE(rig.run_until_ready(100, kFullForward));

  ASSERT_EQ(rig.relay.events.size(), 1u);
  const CoilEvent rest = rig.relay.events[0];
  EXPECT_FALSE(rest.energized);
  EXPECT_EQ(rest.t, kCoast);  // after kCoast coast outputs
  EXPECT_EQ(rig.sw.selected(), Axis::q1);
  EXPECT_EQ(rig.sw.target(), Axis::q1);
  EXPECT_EQ(rig.sw.switches(), 0u);  // the coil was already off: no change
  // Verified after release + bounce, with the last stable_reads reads on NC.
  const uint32_t t_ready = rig.log.back().t;
  EXPECT_GE(t_ready, rest.t + kRelease + kBounce);
  for (const Sample& s : rig.log) EXPECT_TRUE(coasting(s.out)) << "t=" << s.t;
  // The request passes from the tick after ready.
  EXPECT_EQ(rig.tick(kFullForward), kFullForward);
  rig.expect_invariants();
}

TEST(RelaySwitchStartup, DwellRunsFromTheInitWrite) {
  Rig rig;
  ASSERT_EQ(rig.init(), hal::Status::ok);
  ASSERT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
  ASSERT_TRUE(rig.run_until([&] { return rig.sw.selected() == Axis::q2 && rig.sw.ready(); }, 1000));
  const auto changes = rig.relay.changes();
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_GE(changes[0].t - rig.relay.events[0].t, kDwell);
  EXPECT_LE(changes[0].t - rig.relay.events[0].t, kDwell + 1);
  rig.expect_invariants();
}

// ---- Normal operation -------------------------------------------------------

class RelaySwitchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(rig.init(), hal::Status::ok);
    ASSERT_TRUE(rig.run_until_ready());
    rig.run(kDwell);  // the dwell from the start-up write is over
  }
  void TearDown() override { rig.expect_invariants(); }

  // Drives q1 at full duty for a second, requests q2 with the drive still
  // requested, and runs until ready on q2. Returns the request time.
  uint32_t switch_under_full_drive() {
    rig.run(1000, kFullForward);
    const uint32_t t_request = rig.clock.now;
    EXPECT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
    EXPECT_TRUE(rig.run_until([&] { return rig.sw.ready() && rig.sw.selected() == Axis::q2; }, 2000, kFullForward));
    rig.tick(kFullForward);  // the first tick that lets the request through
    return t_request;
  }

  Rig rig;
};

TEST_F(RelaySwitchTest, PassesTheRequestThroughWhenReadyClampedToWhatTheBridgeTakes) {
  EXPECT_EQ(rig.tick(forward(1234)), forward(1234));
  EXPECT_EQ(rig.tick(reverse(hal::kDutyFullQ15)), reverse(hal::kDutyFullQ15));
  EXPECT_EQ(rig.tick(forward(40000)), kFullForward);
  EXPECT_EQ(rig.tick({DriveMode::brake, 5}), kBrakeCmd);
  EXPECT_EQ(rig.tick({DriveMode::coast, 99}), kCoastCmd);
  EXPECT_EQ(rig.tick({static_cast<DriveMode>(7), 1000}), kCoastCmd);
  EXPECT_TRUE(rig.sw.ready());
}

TEST_F(RelaySwitchTest, RequestForTheSelectedAxisDoesNothing) {
  const std::size_t events = rig.relay.events.size();
  EXPECT_EQ(rig.sw.request(Axis::q1), RequestResult::no_change);
  for (int i = 0; i < 1000; ++i) {
    EXPECT_EQ(rig.tick(forward(20000)), forward(20000));
    EXPECT_TRUE(rig.sw.ready());
  }
  EXPECT_EQ(rig.relay.events.size(), events);
  EXPECT_EQ(rig.sw.switches(), 0u);
  EXPECT_EQ(rig.sw.request(static_cast<Axis>(2)), RequestResult::refused);
}

TEST_F(RelaySwitchTest, SwitchIsBreakBeforeMake) {
  const uint32_t t_request = switch_under_full_drive();
  ASSERT_EQ(rig.relay.changes().size(), 1u);
  const CoilEvent coil = rig.relay.changes()[0];
  EXPECT_TRUE(coil.energized);
  EXPECT_EQ(rig.sw.switches(), 1u);

  // Ramp: from the request tick on, monotone down, zero (brake) by the ramp_ms-th tick.
  uint32_t previous = hal::kDutyFullQ15;
  uint32_t t_zero = 0;
  for (uint32_t t = t_request; t < t_request + kRamp; ++t) {
    const DriveCommand out = rig.at(t).out;
    if (out.mode == DriveMode::brake) {
      t_zero = t;
      break;
    }
    ASSERT_EQ(out.mode, DriveMode::forward) << "t=" << t;
    EXPECT_LT(out.duty_q15, previous) << "t=" << t;
    previous = out.duty_q15;
  }
  ASSERT_NE(t_zero, 0u) << "the ramp did not reach zero within ramp_ms";
  EXPECT_EQ(t_zero, t_request + kRamp - 1);

  // Between the ramp and the coil: brake, then at least coast_ms of coast.
  for (uint32_t t = t_zero; t < coil.t - kCoast; ++t) EXPECT_EQ(rig.at(t).out, kBrakeCmd) << "t=" << t;
  for (uint32_t t = coil.t - kCoast; t <= coil.t; ++t) EXPECT_EQ(rig.at(t).out, kCoastCmd) << "t=" << t;
  EXPECT_EQ(rig.sw.stop_timeouts(), 0u);

  // Drive again only after operate + bounce, with stable_reads reads of NO
  // after the last open one.
  const auto enabled = rig.first_from(coil.t, [](const Sample& s) { return !coasting(s.out); });
  ASSERT_TRUE(enabled.has_value());
  EXPECT_GT(enabled->t, coil.t + kOperate + kBounce);
  const auto last_open = std::find_if(rig.log.rbegin(), rig.log.rend(), [](const Sample& s) {
    return s.contact != RelayContact::vertical;
  });
  ASSERT_NE(last_open, rig.log.rend());
  EXPECT_GT(enabled->t, last_open->t + kStableReads);
  EXPECT_GE(last_open->t, coil.t + 1);  // the mock did break and bounce
  EXPECT_LE(enabled->t, coil.t + kOperate + kBounce + kMargin + 1);
  EXPECT_EQ(enabled->out, kFullForward);
}

TEST_F(RelaySwitchTest, RampFollowsTheRequestDownButNeverUp) {
  rig.run(1000, kFullForward);
  const uint32_t t_request = rig.clock.now;
  ASSERT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
  const std::vector<uint16_t> requests = {32767, 10000, 30000, 12000, 11000, 32767, 9000};
  uint32_t previous = hal::kDutyFullQ15;
  for (uint32_t k = 0; k < requests.size(); ++k) {
    const DriveCommand out = rig.tick(forward(requests[k]));
    const uint32_t envelope = hal::kDutyFullQ15 * (kRamp - 1 - k) / kRamp;
    EXPECT_EQ(out.mode, DriveMode::forward);
    EXPECT_EQ(out.duty_q15, std::min({previous, envelope, uint32_t{requests[k]}})) << "k=" << k;
    previous = out.duty_q15;
  }
  // The other direction counts as zero: brake at once.
  EXPECT_EQ(rig.tick(reverse(hal::kDutyFullQ15)), kBrakeCmd);
  EXPECT_EQ(rig.sw.state(), State::braking);
  EXPECT_LT(rig.clock.now, t_request + kRamp);
}

TEST_F(RelaySwitchTest, NoRampWhenNotDriving) {
  rig.run(10, {DriveMode::brake, 0});
  ASSERT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
  EXPECT_EQ(rig.tick(kFullForward), kBrakeCmd);
  EXPECT_EQ(rig.sw.state(), State::braking);
}

TEST_F(RelaySwitchTest, StoppedMotorSwitchesWithoutWaiting) {
  rig.run(kStopWindow + 1);  // idle: the detector has seen a still window already
  const uint32_t t_request = rig.clock.now;
  ASSERT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
  ASSERT_TRUE(rig.run_until_ready());
  const auto coil = rig.first_change_from(t_request);
  ASSERT_TRUE(coil.has_value());
  // braking (1 tick), coasting (kCoast ticks), then the coil.
  EXPECT_EQ(coil->t, t_request + 1 + kCoast);
}

TEST_F(RelaySwitchTest, MinimumDwellBetweenBackToBackSwitches) {
  ASSERT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
  ASSERT_TRUE(rig.run_until([&] { return rig.sw.ready() && rig.sw.selected() == Axis::q2; }, 2000));
  ASSERT_EQ(rig.sw.request(Axis::q1), RequestResult::accepted);
  ASSERT_TRUE(rig.run_until([&] { return rig.sw.ready() && rig.sw.selected() == Axis::q1; }, 2000));
  const auto changes = rig.relay.changes();
  ASSERT_EQ(changes.size(), 2u);
  EXPECT_GE(changes[1].t - changes[0].t, kDwell);
  EXPECT_LE(changes[1].t - changes[0].t, kDwell + 1);  // and not much longer
  // The wait was spent braking (the axis is held), with coast only at its end.
  const uint32_t t_brake_end = changes[1].t - kCoast;
  EXPECT_EQ(rig.at(t_brake_end - 1).out, kBrakeCmd);
  EXPECT_EQ(rig.at(t_brake_end - 1).state, State::braking);
  EXPECT_EQ(rig.sw.switches(), 2u);
}

TEST_F(RelaySwitchTest, RequestBackBeforeTheCoilChangedCancels) {
  rig.run(1000, kFullForward);
  ASSERT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
  rig.run(5, kFullForward);
  ASSERT_EQ(rig.sw.state(), State::ramp_down);
  EXPECT_EQ(rig.sw.request(Axis::q2), RequestResult::no_change);
  EXPECT_EQ(rig.sw.request(Axis::q1), RequestResult::accepted);
  EXPECT_EQ(rig.tick(kFullForward), kCoastCmd);  // the request was computed before ready
  EXPECT_TRUE(rig.sw.ready());
  EXPECT_EQ(rig.tick(kFullForward), kFullForward);
  EXPECT_TRUE(rig.relay.changes().empty());

  // Also from braking and from coasting.
  for (State state : {State::braking, State::coasting}) {
    ASSERT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
    ASSERT_TRUE(rig.run_until_state(state));
    ASSERT_EQ(rig.sw.request(Axis::q1), RequestResult::accepted);
    rig.tick();
    EXPECT_TRUE(rig.sw.ready());
  }
  EXPECT_TRUE(rig.relay.changes().empty());
  EXPECT_EQ(rig.sw.selected(), Axis::q1);
}

TEST_F(RelaySwitchTest, RequestDuringTransferIsCarriedOutAfterIt) {
  ASSERT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
  ASSERT_TRUE(rig.run_until_state(State::transferring));
  EXPECT_EQ(rig.sw.request(Axis::q1), RequestResult::accepted);
  EXPECT_EQ(rig.sw.target(), Axis::q1);
  ASSERT_TRUE(rig.run_until([&] { return rig.sw.ready(); }, 100));
  EXPECT_EQ(rig.sw.selected(), Axis::q2);  // the transfer under way completed
  ASSERT_TRUE(rig.run_until([&] { return rig.sw.ready() && rig.sw.selected() == Axis::q1; }, 2000));
  const auto changes = rig.relay.changes();
  ASSERT_EQ(changes.size(), 2u);
  EXPECT_GE(changes[1].t - changes[0].t, kDwell);
}

// ---- Waiting for the motor to stop --------------------------------------------

TEST_F(RelaySwitchTest, WaitsForASpinningMotorToStop) {
  rig.motors.forced[0] = true;
  rig.motors.rate[0] = 2.0;  // 2000 counts/s, held by an outside torque
  rig.run(kStopWindow);
  const uint32_t t_request = rig.clock.now;
  ASSERT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
  rig.run(300);
  EXPECT_TRUE(rig.relay.changes().empty());
  EXPECT_EQ(rig.sw.state(), State::braking);
  const uint32_t t_stop = rig.clock.now;
  rig.motors.rate[0] = 0.0;
  ASSERT_TRUE(rig.run_until_ready());
  const auto coil = rig.first_change_from(t_request);
  ASSERT_TRUE(coil.has_value());
  // Still means within the threshold (5 counts, 2.5 ticks of this motion) for a window.
  EXPECT_GE(coil->t, t_stop + kStopWindow + kCoast - 2);
  EXPECT_LE(coil->t, t_stop + kStopWindow + kCoast + 1);  // a window, not the timeout
  EXPECT_EQ(rig.sw.stop_timeouts(), 0u);
}

TEST_F(RelaySwitchTest, DecayingMotorIsBelowTheStopRateWhenTheCoilChanges) {
  const uint32_t t_request = switch_under_full_drive();
  const auto coil = rig.first_change_from(t_request);
  ASSERT_TRUE(coil.has_value());
  EXPECT_EQ(rig.sw.stop_timeouts(), 0u);
  // Braking really was needed: the motor was turning fast when asked.
  EXPECT_GT(rig.at(t_request).rate_q[0], 5.0);
  const double rate_at_coast = rig.at(coil->t - kCoast).rate_q[0];
  EXPECT_LE(std::abs(rate_at_coast), kStopRateCountsPerTick);
  // ... and it was not below it for much longer than a window before.
  const auto below = rig.first_from(t_request, [](const Sample& s) {
    return std::abs(s.rate_q[0]) <= kStopRateCountsPerTick;
  });
  ASSERT_TRUE(below.has_value());
  EXPECT_LE(coil->t, below->t + kStopWindow + kCoast + 1);
}

TEST_F(RelaySwitchTest, SlowCreepBelowTheStopRateCountsAsStopped) {
  rig.motors.forced[0] = true;
  rig.motors.rate[0] = 0.08;  // 80 counts/s
  ASSERT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
  ASSERT_TRUE(rig.run_until_ready(kStopTimeout));
  EXPECT_EQ(rig.sw.stop_timeouts(), 0u);
}

TEST_F(RelaySwitchTest, StopTimeoutProceedsInCoast) {
  rig.motors.forced[0] = true;
  rig.motors.rate[0] = -3.0;
  rig.run(10);  // already turning when asked (an onset shorter than the threshold looks still)
  const uint32_t t_request = rig.clock.now;
  ASSERT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
  ASSERT_TRUE(rig.run_until_ready(2000));
  const auto coil = rig.first_change_from(t_request);
  ASSERT_TRUE(coil.has_value());
  // braking entered at t_request (no ramp), left after stop_timeout, then coast.
  EXPECT_EQ(coil->t, t_request + kStopTimeout + kCoast);
  EXPECT_EQ(rig.sw.stop_timeouts(), 1u);
  // The contact broke with the bridge off although the motor still turned.
  EXPECT_EQ(rig.at(coil->t).out, kCoastCmd);
  EXPECT_EQ(rig.at(coil->t + 1).contact, RelayContact::open);
  EXPECT_EQ(rig.at(coil->t + 1).rate_q[0], -3.0);
}

TEST_F(RelaySwitchTest, EncoderErrorIsNoProofOfStandstill) {
  rig.encoders.status[0] = hal::Status::io_error;
  const uint32_t t_request = rig.clock.now;
  ASSERT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
  ASSERT_TRUE(rig.run_until_ready(2000));
  const auto coil = rig.first_change_from(t_request);
  ASSERT_TRUE(coil.has_value());
  EXPECT_EQ(coil->t, t_request + kStopTimeout + kCoast);
  EXPECT_EQ(rig.sw.stop_timeouts(), 1u);
  EXPECT_GT(rig.encoders.reads[0], 0);
}

TEST_F(RelaySwitchTest, EncoderWrapIsNotMotion) {
  // Creeps at 50 counts/s across INT32_MAX -> INT32_MIN 40 ticks from now.
  rig.encoders.position[0] = 2147483646.0;
  rig.motors.forced[0] = true;
  rig.motors.rate[0] = 0.05;
  rig.run(kStopWindow + 10);
  ASSERT_GT(rig.encoders.position[0], 2147483648.0);
  const uint32_t t_request = rig.clock.now;
  ASSERT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
  ASSERT_TRUE(rig.run_until_ready(kStopTimeout));
  // Still for a whole window across the wrap: no waiting at all.
  const auto coil = rig.first_change_from(t_request);
  ASSERT_TRUE(coil.has_value());
  EXPECT_EQ(coil->t, t_request + 1 + kCoast);
}

TEST_F(RelaySwitchTest, ReadsOnlyTheConnectedEncoder) {
  rig.encoders.reads = {0, 0};
  rig.run(100);
  EXPECT_EQ(rig.encoders.reads[0], 100);
  EXPECT_EQ(rig.encoders.reads[1], 0);
}

// ---- Faults -----------------------------------------------------------------

TEST_F(RelaySwitchTest, ContactThatNeverMakesIsATransferFault) {
  rig.relay.never_makes = true;
  ASSERT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
  ASSERT_TRUE(rig.run_until_state(State::fault, 2000, kFullForward));
  EXPECT_EQ(rig.sw.fault(), Fault::transfer_failed);
  const auto changes = rig.relay.changes();
  ASSERT_EQ(changes.size(), 1u);
  const uint32_t t_fault = rig.log.back().t;
  EXPECT_EQ(t_fault, changes[0].t + kOperate + kBounce + kMargin);
  EXPECT_EQ(rig.sw.selected(), Axis::q1);

  // Drive stays off, the coil goes back to rest at once (the bridge has long
  // been coasting), requests are refused.
  EXPECT_EQ(rig.sw.request(Axis::q1), RequestResult::refused);
  rig.run(1000, kFullForward);
  EXPECT_TRUE(std::all_of(rig.log.begin(), rig.log.end(), [t_fault](const Sample& s) {
    return s.t < t_fault || coasting(s.out);
  }));
  EXPECT_FALSE(rig.relay.coil());
  ASSERT_EQ(rig.relay.changes().size(), 2u);
  EXPECT_EQ(rig.relay.changes()[1].t, t_fault + 1);
  EXPECT_EQ(rig.sw.state(), State::fault);

  // Cleared while still broken: the NC check fails the same way.
  rig.sw.clear_fault();
  EXPECT_EQ(rig.sw.state(), State::starting);
  EXPECT_EQ(rig.sw.fault(), Fault::none);
  ASSERT_TRUE(rig.run_until_state(State::fault, 100, kFullForward));
  EXPECT_EQ(rig.sw.fault(), Fault::transfer_failed);

  // Repaired: clear_fault verifies NC and the switch is ready on q1.
  rig.relay.never_makes = false;
  rig.sw.clear_fault();
  ASSERT_TRUE(rig.run_until_ready(100, kFullForward));
  EXPECT_EQ(rig.sw.selected(), Axis::q1);
  EXPECT_EQ(rig.sw.target(), Axis::q1);
  EXPECT_EQ(rig.tick(kFullForward), kFullForward);
}

TEST_F(RelaySwitchTest, WeldedNcContactIsDetected) {
  rig.relay.weld();  // NC welded shut
  ASSERT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
  ASSERT_TRUE(rig.run_until_state(State::fault, 2000, kFullForward));
  EXPECT_EQ(rig.sw.fault(), Fault::contact_welded);
  const auto coil = rig.relay.changes().at(0);
  EXPECT_EQ(rig.log.back().t, coil.t + kOperate + kBounce + kMargin);
  rig.run(100, kFullForward);
  EXPECT_FALSE(rig.relay.coil());
  EXPECT_TRUE(coasting(rig.log.back().out));

  // NC is where the rest position expects it: ready on q1 again, and the next
  // attempt at q2 faults again.
  rig.sw.clear_fault();
  ASSERT_TRUE(rig.run_until_ready(100));
  EXPECT_EQ(rig.sw.selected(), Axis::q1);
  ASSERT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
  ASSERT_TRUE(rig.run_until_state(State::fault, 2000));
  EXPECT_EQ(rig.sw.fault(), Fault::contact_welded);
}

TEST_F(RelaySwitchTest, WeldedNoContactIsDetectedAndClearFaultCannotHideIt) {
  ASSERT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
  ASSERT_TRUE(rig.run_until_ready());
  rig.run(kDwell);
  rig.relay.weld();  // NO welded shut
  ASSERT_EQ(rig.sw.request(Axis::q1), RequestResult::accepted);
  ASSERT_TRUE(rig.run_until_state(State::fault, 2000, kFullForward));
  EXPECT_EQ(rig.sw.fault(), Fault::contact_welded);
  EXPECT_EQ(rig.sw.selected(), Axis::q2);
  rig.sw.clear_fault();
  ASSERT_TRUE(rig.run_until_state(State::fault, 100, kFullForward));
  EXPECT_EQ(rig.sw.fault(), Fault::contact_welded);
  for (const Sample& s : rig.log) {
    if (s.state == State::fault) {
      EXPECT_TRUE(coasting(s.out));
    }
  }
  // Unwelded, the recovery settles on NC.
  rig.relay.unweld();
  rig.sw.clear_fault();
  ASSERT_TRUE(rig.run_until_ready(100));
  EXPECT_EQ(rig.sw.selected(), Axis::q1);
}

TEST_F(RelaySwitchTest, ContactDroppedWhileDrivingCutsTheDriveAtOnce) {
  ASSERT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
  ASSERT_TRUE(rig.run_until_ready());
  rig.run(kDwell, kFullForward);
  ASSERT_EQ(rig.log.back().out, kFullForward);
  const std::size_t changes_before = rig.relay.changes().size();

  rig.relay.forced = RelayContact::open;
  const uint32_t t_drop = rig.clock.now;
  // The tick that reads the open contact lets nothing through. (The rig does
  // not count this as hot: the drop is the relay's doing, not the firmware's.)
  const RelayContact before = rig.relay.peek();
  EXPECT_EQ(rig.tick(kFullForward), kCoastCmd);
  EXPECT_EQ(before, RelayContact::open);
  EXPECT_EQ(rig.sw.state(), State::fault);
  EXPECT_EQ(rig.sw.fault(), Fault::contact_lost);
  EXPECT_EQ(rig.sw.request(Axis::q1), RequestResult::refused);

  // The coil goes to rest once the bridge has coasted for coast_ms, no sooner.
  rig.run(100, kFullForward);
  const auto changes = rig.relay.changes();
  ASSERT_EQ(changes.size(), changes_before + 1);
  EXPECT_FALSE(changes.back().energized);
  EXPECT_EQ(changes.back().t, t_drop + kCoast);
  for (const Sample& s : rig.log) {
    if (s.t >= t_drop) {
      EXPECT_TRUE(coasting(s.out)) << "t=" << s.t;
    }
  }

  // The contact comes back: clear_fault re-verifies NC and is ready on q1.
  rig.relay.forced.reset();
  rig.sw.clear_fault();
  ASSERT_TRUE(rig.run_until_ready(100));
  EXPECT_EQ(rig.sw.selected(), Axis::q1);
}

TEST_F(RelaySwitchTest, ContactJumpingToTheOtherSideIsLost) {
  rig.run(10, forward(1000));
  rig.relay.forced = RelayContact::vertical;
  EXPECT_EQ(rig.tick(forward(1000)), kCoastCmd);
  EXPECT_EQ(rig.sw.fault(), Fault::contact_lost);
  rig.run(100);
  EXPECT_TRUE(rig.relay.changes().empty());  // the coil was off already
  rig.relay.forced.reset();
}

TEST_F(RelaySwitchTest, ContactLostDuringTheRampIsAFaultToo) {
  rig.run(1000, kFullForward);
  ASSERT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
  rig.run(3, kFullForward);
  rig.relay.forced = RelayContact::open;
  EXPECT_EQ(rig.tick(kFullForward), kCoastCmd);
  EXPECT_EQ(rig.sw.fault(), Fault::contact_lost);
  rig.relay.forced.reset();
}

TEST_F(RelaySwitchTest, ClearFaultOutsideAFaultDoesNothing) {
  rig.sw.clear_fault();
  EXPECT_TRUE(rig.sw.ready());
  EXPECT_EQ(rig.tick(forward(5)), forward(5));
  ASSERT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
  rig.tick();
  rig.sw.clear_fault();
  EXPECT_EQ(rig.sw.state(), State::braking);
  EXPECT_EQ(rig.sw.target(), Axis::q2);
}

TEST_F(RelaySwitchTest, ChatterWithinTheMarginWaitsForStableReads) {
  rig.relay.timing.operate_ticks = kOperate;  // the datasheet maximum
  rig.relay.timing.bounce_gaps = 2;           // 4 ticks of chatter: beyond bounce_ms
  ASSERT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
  ASSERT_TRUE(rig.run_until_ready());
  const CoilEvent coil = rig.relay.changes().at(0);
  const uint32_t t_ready = rig.log.back().t;
  const uint32_t t_settled = coil.t + kOperate + 2 * 2;  // first read after the last gap
  EXPECT_EQ(rig.at(t_settled - 1).contact, RelayContact::open);
  EXPECT_EQ(t_ready, t_settled + kStableReads - 1);
  EXPECT_EQ(rig.tick(kFullForward), kFullForward);
}

TEST_F(RelaySwitchTest, ChatterBeyondTheMarginIsATransferFault) {
  rig.relay.timing.operate_ticks = kOperate;
  rig.relay.timing.bounce_gaps = 5;
  ASSERT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
  ASSERT_TRUE(rig.run_until_state(State::fault));
  EXPECT_EQ(rig.sw.fault(), Fault::transfer_failed);
}

// ---- Other tick rates ---------------------------------------------------------

TEST(RelaySwitchTiming, DurationsScaleWithTheTickRate) {
  Config config = kDefaults;
  config.tick_hz = 2000;
  Rig rig(config);
  ASSERT_EQ(rig.init(), hal::Status::ok);
  ASSERT_TRUE(rig.run_until_ready());
  EXPECT_EQ(rig.relay.events.at(0).t, 2 * kCoast);
  rig.run(2000, kFullForward);
  const uint32_t t_request = rig.clock.now;
  ASSERT_EQ(rig.sw.request(Axis::q2), RequestResult::accepted);
  ASSERT_TRUE(rig.run_until([&] { return rig.sw.ready() && rig.sw.selected() == Axis::q2; }, 4000, kFullForward));
  rig.tick(kFullForward);
  const auto zero = rig.first_from(t_request, [](const Sample& s) { return s.out.mode != DriveMode::forward; });
  ASSERT_TRUE(zero.has_value());
  EXPECT_EQ(zero->t, t_request + 2 * kRamp - 1);
  const CoilEvent coil = rig.relay.changes().at(0);
  EXPECT_TRUE(rig.coast_for(coil.t, 2 * kCoast));
  EXPECT_GE(coil.t - rig.relay.events.at(0).t, 2 * kDwell);
  const auto enabled = rig.first_from(coil.t, [](const Sample& s) { return !coasting(s.out); });
  ASSERT_TRUE(enabled.has_value());
  EXPECT_GT(enabled->t, coil.t + 2 * (kOperate + kBounce));
  rig.expect_invariants();
}

// ---- Randomized ---------------------------------------------------------------

// Random requests and random requested drive over 100k ticks, relay timing drawn
// within the datasheet at every transfer, motors sometimes pushed from outside.
TEST(RelaySwitchRandom, InvariantsHoldOverAHundredThousandTicks) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(seed);
    std::mt19937 rng(seed);
    auto uniform = [&rng](uint32_t lo, uint32_t hi) { return std::uniform_int_distribution<uint32_t>(lo, hi)(rng); };
    auto chance = [&rng](double p) { return std::bernoulli_distribution(p)(rng); };

    Rig rig;
    rig.relay.next_timing = [&] {
      return MockRelay::Timing{uniform(1, 2), uniform(2, kOperate), uniform(1, kRelease), uniform(0, 1)};
    };
    ASSERT_EQ(rig.init(), hal::Status::ok);

    DriveCommand requested = kCoastCmd;
    uint32_t accepted = 0;
    int violations = 0;
    for (uint32_t i = 0; i < 100'000; ++i) {
      if (chance(0.002)) {
        if (rig.sw.request(chance(0.5) ? Axis::q1 : Axis::q2) == RequestResult::accepted) ++accepted;
      }
      if (chance(0.05)) {
        const uint32_t pick = uniform(0, 9);
        const auto duty = static_cast<uint16_t>(uniform(0, 40'000));
        requested = pick < 4 ? forward(duty) : pick < 8 ? reverse(duty) : pick < 9 ? kBrakeCmd : kCoastCmd;
      }
      if (chance(0.001)) {
        const std::size_t axis = uniform(0, 1);
        rig.motors.forced[axis] = chance(0.5);
        rig.motors.rate[axis] = static_cast<double>(uniform(0, 400)) / 100.0 - 2.0;
      }
      const DriveCommand out = rig.tick(requested);

      // The gate never adds drive: the output is the (clamped) request, brake or coast.
      const bool passed = out.mode == requested.mode &&
                          out.duty_q15 <= std::min<uint32_t>(requested.duty_q15, hal::kDutyFullQ15);
      if (!(passed || out == kBrakeCmd || out == kCoastCmd)) ++violations;
      if (rig.sw.state() == State::fault) ++violations;
    }
    EXPECT_EQ(violations, 0);
    rig.expect_invariants();

    // Every coil change at least min_dwell after the previous write that changed
    // the coil (and after the start-up write).
    const auto& events = rig.relay.events;
    ASSERT_FALSE(events.empty());
    uint32_t t_previous = events[0].t;
    uint32_t changes = 0;
    for (std::size_t k = 1; k < events.size(); ++k) {
      if (!events[k].changed) continue;
      EXPECT_GE(events[k].t - t_previous, kDwell) << "change at t=" << events[k].t;
      t_previous = events[k].t;
      ++changes;
    }
    EXPECT_EQ(changes, rig.sw.switches());
    EXPECT_GT(changes, 20u);  // it did switch, often
    EXPECT_GT(accepted, changes / 2);

    // And it ends where it was last asked to be.
    ASSERT_TRUE(rig.run_until_ready(2000));
    ASSERT_TRUE(rig.run_until([&] { return rig.sw.ready() && rig.sw.selected() == rig.sw.target(); }, 2000));
    rig.expect_invariants();
  }
}

}  // namespace
