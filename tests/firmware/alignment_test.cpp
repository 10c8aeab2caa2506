// The alignment supervisor alone: a fake motion layer and a noiseless beam.
#include "aa/fw/alignment.hpp"

#include "align_fakes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace aa::fw {
namespace {

constexpr double kHpbwDeg = 1.888;
constexpr double kExpectedDbm = -33.5;
// Verify's slope probes, the only motion a fade may cause: +d, -d, +d and back
// on each axis (6 d per axis) with d = HPBW / 15, plus 5 % for rounding.
constexpr double kSlopeProbesTravelMdeg = 2 * 6 * kHpbwDeg * 1000.0 / 15 * 1.05;

class Rig {
 public:
  Rig() : nv_store(nv), supervisor(motion, rsl, nv_store) {
    EXPECT_EQ(rsl.configure(fake_rsl_config(kExpectedDbm, 80, 30)), hal::Status::ok);
    AlignmentSupervisor::Config ac;
    ac.rsl_lag_ms = 0;  // the fake beam has no AGC lag
    EXPECT_EQ(supervisor.configure(ac), hal::Status::ok);
  }

  // The beam's level now: a parabola around the far end, minus any fade.
  double rsl_dbm() const {
    const double d1 = (motion.q[0] - peak_mdeg[0]) / 1000.0;
    const double d2 = (motion.q[1] - peak_mdeg[1]) / 1000.0;
    return kExpectedDbm - 12.0 * (d1 * d1 + d2 * d2) / (kHpbwDeg * kHpbwDeg) - fade_db;
  }

  void run_s(double seconds) {
    for (int i = 0; i < static_cast<int>(seconds * 100); ++i) {
      motion.step();
      const double dbm = rsl_dbm() + noise_db_rms * gauss(rng);
      feed_rsl(rsl, dbm, ++seq);
      AlignmentSupervisor::Event e{};
      if (supervisor.update(e)) events.push_back(std::string(mode_name(e.from)) + ">" + mode_name(e.to));
      t_s += 0.01;
    }
  }

  static const char* mode_name(AlignMode m) { return align_mode_name(m); }

  FakeMotion motion;
  hal_testing::FakeClock clock;
  hal_testing::FakeNvStorage nv{clock};
  NvPosition nv_store;
  RslMonitor rsl;
  AlignmentSupervisor supervisor;
  double peak_mdeg[2] = {0.0, 0.0};
  double fade_db = 0.0;
  double noise_db_rms = 0.0;  // white, per reading
  std::mt19937_64 rng{1};
  std::normal_distribution<double> gauss{0.0, 1.0};
  uint32_t seq = 0;
  double t_s = 0.0;
  std::vector<std::string> events;
};

TEST(Alignment, StoresTheCommissionedPositionAndStaysPut) {
  Rig rig;
  rig.run_s(15);
  EXPECT_TRUE(rig.events.empty());
  EXPECT_EQ(rig.motion.travel_mdeg, 0.0);
  EXPECT_TRUE(rig.supervisor.status().has_last_good);
}

TEST(Alignment, ASlipIsPeakedWithoutASearch) {
  Rig rig;
  rig.run_s(15);
  rig.peak_mdeg[0] = 700;  // the far end now needs q = (0.7, -0.5) deg
  rig.peak_mdeg[1] = -500;
  rig.run_s(30);
  ASSERT_FALSE(rig.events.empty());
  EXPECT_EQ(rig.events.front(), "monitor>peak");
  EXPECT_EQ(rig.events.back(), "peak>monitor");
  EXPECT_EQ(std::count(rig.events.begin(), rig.events.end(), "peak>acquire"), 0);
  // It stops within 0.3 dB of plan: 0.3 dB of pointing loss is 0.3 deg off.
  EXPECT_GT(rig.rsl_dbm(), kExpectedDbm - 0.3);
  EXPECT_NEAR(rig.motion.q[0], 700, 300);
  EXPECT_NEAR(rig.motion.q[1], -500, 300);
  EXPECT_EQ(rig.supervisor.mode(), AlignMode::monitor);
}

// Runs the rig for seconds, returning the furthest each joint went in either direction.
struct Reach {
  double max_mdeg[2] = {0.0, 0.0};
  double min_mdeg[2] = {0.0, 0.0};
};
Reach run_tracking_reach(Rig& rig, double seconds) {
  Reach r;
  for (int i = 0; i < static_cast<int>(seconds * 100); ++i) {
    rig.run_s(0.01);
    for (int a = 0; a < 2; ++a) {
      r.max_mdeg[a] = std::max(r.max_mdeg[a], rig.motion.q[a]);
      r.min_mdeg[a] = std::min(r.min_mdeg[a], rig.motion.q[a]);
    }
  }
  return r;
}

TEST(Alignment, AFirstSweepThatHeadsDownhillTurnsBack) {
  Rig rig;
  rig.run_s(15);
  rig.peak_mdeg[0] = -1200;  // behind the first sweep, which heads to +q1
  const Reach reach = run_tracking_reach(rig, 30);
  EXPECT_EQ(rig.events.back(), "peak>monitor");
  EXPECT_GT(rig.rsl_dbm(), kExpectedDbm - 0.3);
  // The full first sweep would have gone 1100 mdeg the wrong way.
  EXPECT_LT(reach.max_mdeg[0], 800);
  EXPECT_GT(reach.max_mdeg[0], 100);  // it did head that way first
}

TEST(Alignment, AnAxisAlreadyOnTheBeamIsNotSwept) {
  Rig rig;
  rig.run_s(15);
  rig.peak_mdeg[0] = 1000;  // a slip in the horizontal only
  const Reach reach = run_tracking_reach(rig, 30);
  EXPECT_EQ(rig.events.back(), "peak>monitor");
  EXPECT_GT(rig.rsl_dbm(), kExpectedDbm - 0.3);
  // No first-round sweep of the vertical (at least 450 mdeg); refinement sweeps
  // are a quarter of 1100 mdeg, centred.
  EXPECT_LT(reach.max_mdeg[1] - reach.min_mdeg[1], 300);
}

// Runs body on rigs with 0.3 dB rms reading noise, 20 seeds, each after 15 s at plan.
template <typename Body>
void on_noisy_rigs(Body body) {
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    Rig rig;
    rig.noise_db_rms = 0.3;
    rig.rng.seed(seed);
    rig.run_s(15);
    body(rig, seed);
  }
}

// A slip a little under half the beamwidth (a 2 dB drop) in 0.3 dB rms noise
// is a step, not a fade: straight to peak, on every seed.
TEST(Alignment, ASmallSlipInNoiseIsASuddenDrop) {
  on_noisy_rigs([](Rig& rig, uint64_t seed) {
    rig.peak_mdeg[0] = -713;
    rig.peak_mdeg[1] = -249;
    rig.run_s(5);
    ASSERT_FALSE(rig.events.empty()) << "seed " << seed;
    EXPECT_EQ(rig.events.front(), "monitor>peak") << "seed " << seed;
  });
}

// A rain cell: 20 dB over 10 s on a raised cosine, falling faster and faster
// (up to 3 dB/s) for 5 s, then slower: no step, though it falls by more than
// the margin within a second.
TEST(Alignment, AnAcceleratingFadeIsNotASlip) {
  on_noisy_rigs([](Rig& rig, uint64_t seed) {
    for (int i = 0; i <= 100; ++i) {
      rig.fade_db = 10.0 * (1.0 - std::cos(std::numbers::pi * i / 100.0));
      rig.run_s(0.1);
    }
    rig.run_s(20);
    ASSERT_FALSE(rig.events.empty()) << "seed " << seed;
    EXPECT_EQ(rig.events.front(), "monitor>verify") << "seed " << seed;
    EXPECT_LT(rig.motion.travel_mdeg, kSlopeProbesTravelMdeg) << "seed " << seed;
  });
}

TEST(Alignment, ALostBeamIsFoundBySearching) {
  Rig rig;
  rig.run_s(15);
  rig.peak_mdeg[0] = -4200;  // 4.2 deg: far outside the beam (the parabola stands for its main lobe)
  rig.peak_mdeg[1] = 1500;
  rig.run_s(200);
  // Deep and sudden: the shape probe finds no main beam where the mount points, then the search.
  ASSERT_GE(rig.events.size(), 2u);
  EXPECT_EQ(rig.events[0], "monitor>verify");
  EXPECT_EQ(rig.events[1], "verify>acquire");
  EXPECT_NE(std::find(rig.events.begin(), rig.events.end(), "acquire>peak"), rig.events.end());
  EXPECT_EQ(rig.supervisor.mode(), AlignMode::monitor);
  EXPECT_GT(rig.rsl_dbm(), kExpectedDbm - 0.2);
}

TEST(Alignment, ASlowFadeIsProbedAndNotChased) {
  Rig rig;
  rig.run_s(15);
  const double travel_before = rig.motion.travel_mdeg;
  for (int i = 0; i < 100; ++i) {  // 10 dB over 10 s, then it stays
    rig.fade_db += 0.1;
    rig.run_s(0.1);
  }
  rig.run_s(40);
  ASSERT_GE(rig.events.size(), 2u);
  EXPECT_EQ(rig.events[0], "monitor>verify");
  EXPECT_EQ(rig.events[1], "verify>monitor");
  EXPECT_TRUE(rig.supervisor.status().fade);
  EXPECT_LT(rig.motion.travel_mdeg - travel_before, kSlopeProbesTravelMdeg);
  EXPECT_NEAR(rig.motion.q[0], 0, 5);
  EXPECT_NEAR(rig.motion.q[1], 0, 5);
}

// A fade this end cannot fix is re-checked after 5, 10, 20, 40 ... min, not
// every 5 min: 2 h of it cost 5 probes (each two relay operations), not 24.
TEST(Alignment, AFadeThatStaysIsRecheckedLessAndLessOften) {
  Rig rig;
  rig.run_s(15);
  for (int i = 0; i < 100; ++i) {  // 10 dB over 10 s, then it stays
    rig.fade_db += 0.1;
    rig.run_s(0.1);
  }
  rig.run_s(2 * 3600);
  const auto probes = std::count(rig.events.begin(), rig.events.end(), "monitor>verify");
  EXPECT_EQ(probes, 5);  // at the fade, then after 5 + 10 + 20 + 40 min (75 min; the next is due at 155)
  EXPECT_TRUE(rig.supervisor.status().fade);
  EXPECT_EQ(std::count(rig.events.begin(), rig.events.end(), "monitor>acquire"), 0);
}

TEST(Alignment, HoldStopsAutomaticAlignmentAndStartAlignResumesIt) {
  Rig rig;
  rig.run_s(15);
  rig.supervisor.hold();
  rig.peak_mdeg[0] = 600;
  rig.run_s(10);
  EXPECT_EQ(rig.supervisor.mode(), AlignMode::hold);
  EXPECT_EQ(rig.motion.travel_mdeg, 0.0);
  rig.supervisor.start_align();
  rig.run_s(20);
  EXPECT_EQ(rig.supervisor.mode(), AlignMode::monitor);
  EXPECT_NEAR(rig.motion.q[0], 600, 60);
}

TEST(Alignment, AMotionFaultStopsEverything) {
  Rig rig;
  rig.run_s(15);
  rig.motion.fault_flag = true;
  rig.peak_mdeg[1] = 800;
  rig.run_s(10);
  EXPECT_EQ(rig.supervisor.mode(), AlignMode::fault);
  EXPECT_EQ(rig.motion.travel_mdeg, 0.0);
  rig.motion.fault_flag = false;
  rig.run_s(20);
  EXPECT_NE(rig.supervisor.mode(), AlignMode::fault);
}

TEST(Alignment, RejectsNonsenseConfig) {
  Rig rig;
  AlignmentSupervisor::Config c;
  c.beamwidth_mdeg = 10;
  FakeMotion motion;
  hal_testing::FakeClock clock;
  hal_testing::FakeNvStorage nv{clock};
  NvPosition store(nv);
  RslMonitor rsl;
  AlignmentSupervisor s(motion, rsl, store);
  EXPECT_EQ(s.configure(c), hal::Status::out_of_range);
  c = AlignmentSupervisor::Config{};
  c.search_step_mdeg = c.beamwidth_mdeg;  // more than half a beamwidth
  EXPECT_EQ(s.configure(c), hal::Status::out_of_range);
}

}  // namespace
}  // namespace aa::fw
