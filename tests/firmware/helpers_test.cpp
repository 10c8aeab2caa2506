// The firmware's one copy of each small helper: ms_to_ticks (ticks.hpp),
// hal::other_axis (status.hpp), abs32 and abs(Fixed) (fixed_point.hpp), at
// their extremes; and the alignment context's ms_to_ticks, which used to form
// ms * tick_hz in 32 bits and wrapped past 2^32.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>

#include "align_fakes.hpp"
#include "aa/fw/isqrt.hpp"
#include "aa/fw/align_context.hpp"
#include "aa/fw/fixed_point.hpp"
#include "aa/fw/ticks.hpp"
#include "aa/hal/status.hpp"

namespace aa::fw {
namespace {

constexpr uint32_t kU32Max = std::numeric_limits<uint32_t>::max();

TEST(MsToTicks, RoundsUpSoEveryConfiguredTimeIsAMinimum) {
  EXPECT_EQ(ms_to_ticks(0, 1000), 0u);
  EXPECT_EQ(ms_to_ticks(1, 1000), 1u);
  EXPECT_EQ(ms_to_ticks(1, 100), 1u);    // 0.1 tick: one whole tick
  EXPECT_EQ(ms_to_ticks(10, 100), 1u);   // exact
  EXPECT_EQ(ms_to_ticks(11, 100), 2u);   // 1.1 ticks
  EXPECT_EQ(ms_to_ticks(1, 100'000), 100u);
  EXPECT_EQ(ms_to_ticks(kU32Max, 0), 0u);
}

TEST(MsToTicks, ExactWhereTheProductPasses32Bits) {
  // 4 294 968 ms at 1 kHz: the product 4 294 968 000 is past 2^32 (a 32-bit
  // product would wrap to 704 and give 1 tick).
  EXPECT_EQ(ms_to_ticks(4'294'968, 1000), 4'294'968u);
  EXPECT_EQ(ms_to_ticks(kU32Max, 1000), kU32Max);  // the largest exact result
  EXPECT_EQ(ms_to_ticks(kU32Max / 100, 100), kU32Max / 1000 + 1u);
}

TEST(MsToTicks, SaturatesBeyondUint32) {
  EXPECT_EQ(ms_to_ticks(kU32Max, 1001), kU32Max);
  EXPECT_EQ(ms_to_ticks(kU32Max, kU32Max), kU32Max);  // the largest product, 2^64 - 2^33 + 1, fits in 64 bits
  EXPECT_EQ(ms_to_ticks(4'294'968, kU32Max), kU32Max);
}

TEST(MsToTicks, TheAlignmentContextsDoesNotWrap) {
  FakeMotion motion;
  hal_testing::FakeClock clock;
  hal_testing::FakeNvStorage nv{clock};
  NvPosition nv_store(nv);
  RslMonitor rsl;
  AlignContext ctx(motion, rsl, nv_store);
  ctx.config.tick_hz = 100;
  EXPECT_EQ(ctx.ms_to_ticks(10), 1u);
  // 42 949 673 ms x 100 Hz = 4 294 967 300 > 2^32: was (4 + 999) / 1000 = 1 tick.
  EXPECT_EQ(ctx.ms_to_ticks(42'949'673), 4'294'968u);
  ctx.config.tick_hz = 1000;
  EXPECT_EQ(ctx.ms_to_ticks(kU32Max), kU32Max);
}

TEST(OtherAxis, IsTheOtherJoint) {
  static_assert(hal::other_axis(hal::Axis::q1) == hal::Axis::q2);
  static_assert(hal::other_axis(hal::Axis::q2) == hal::Axis::q1);
  EXPECT_EQ(hal::other_axis(hal::other_axis(hal::Axis::q2)), hal::Axis::q2);
}

TEST(Abs, SaturatesAtTheMostNegativeValue) {
  EXPECT_EQ(abs32(0), 0);
  EXPECT_EQ(abs32(-5), 5);
  EXPECT_EQ(abs32(5), 5);
  EXPECT_EQ(abs32(kInt32Max), kInt32Max);
  EXPECT_EQ(abs32(-kInt32Max), kInt32Max);
  EXPECT_EQ(abs32(kInt32Min), kInt32Max);  // -INT32_MIN does not fit: saturated, not wrapped
  EXPECT_EQ(abs(Q16_16::from_int(-3)), Q16_16::from_int(3));
  EXPECT_EQ(abs(Q16_16::from_raw(-1)), Q16_16::from_raw(1));
  EXPECT_EQ(abs(Q16_16::min()), Q16_16::max());
  EXPECT_EQ(abs(Q16_16::max()), Q16_16::max());
}

}  // namespace
}  // namespace aa::fw

namespace aa::fw {
namespace {

// floor(sqrt(x)): r^2 <= x < (r + 1)^2, on both word sizes and across their seam.
TEST(Isqrt, IsTheFloorOfTheSquareRootOnBothWordSizes) {
  const auto is_floor_root = [](uint64_t x) {
    const uint64_t r = isqrt(x);  // < 2^32, so r * r does not wrap; (r + 1)^2 > x as r + 1 > x / (r + 1)
    return r < (uint64_t{1} << 32) && r * r <= x && r + 1 > x / (r + 1);
  };
  for (const uint64_t x : {uint64_t{0}, uint64_t{1}, uint64_t{2}, uint64_t{3}, uint64_t{4}, uint64_t{UINT32_MAX} - 1,
                           uint64_t{UINT32_MAX}, uint64_t{UINT32_MAX} + 1, uint64_t{65535} * 65535, uint64_t{65536} * 65536,
                           uint64_t{UINT32_MAX} * UINT32_MAX, UINT64_MAX - 1, UINT64_MAX}) {
    EXPECT_TRUE(is_floor_root(x)) << x;
  }
  uint64_t x = 0x9E3779B97F4A7C15u;
  for (int i = 0; i < 200000; ++i) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    ASSERT_TRUE(is_floor_root(x)) << x;
    ASSERT_TRUE(is_floor_root(x >> 32)) << (x >> 32);
  }
}

}  // namespace
}  // namespace aa::fw

namespace aa::fw {
namespace {

// An alignment context on a fake motion layer.
struct AngleRig {
  FakeMotion motion;
  hal_testing::FakeClock clock;
  hal_testing::FakeNvStorage nv{clock};
  NvPosition nv_store{nv};
  RslMonitor rsl;
  AlignContext ctx{motion, rsl, nv_store};
  AlignConfig config = [] {
    AlignConfig c;
    c.tick_hz = 100;
    return c;
  }();
  void configure(uint32_t rsl_lag_ms) {
    config.rsl_lag_ms = rsl_lag_ms;
    ctx.configure(config);
  }
};

// The angle history keeps each tick's step (int16 mdeg) and the angle at the
// reading's lag: every sample pairs the reading with the angle an int32
// history of every tick holds that many ticks back, through moves in both
// directions, lag changes (configure()), and the history's wrap.
TEST(AngleHistory, SamplesTheAngleAtTheReadingsLagAsAFullHistoryWould) {
  AngleRig rig;
  FakeMotion& motion = rig.motion;
  AlignContext& ctx = rig.ctx;
  rig.configure(0);
  std::vector<int32_t> full[2];  // every tick's angle; before the first, 0
  uint32_t seq = 0;
  for (int t = 0; t < 3000; ++t) {
    if (t % 400 == 0) rig.configure(static_cast<uint32_t>((t * 7) % 2550));  // up to 255 ticks
    // A sawtooth of steps up to +-2.9 deg a tick (the horizontal axis's top
    // rate is 29 deg/s: 0.29 deg a tick), the two axes apart.
    motion.q[0] = 20000.0 * std::sin(t * 0.013) + (t % 17) * 3.0;
    motion.q[1] = -15000.0 + 10.0 * (t % 300);
    ctx.tick();
    for (int a = 0; a < 2; ++a) full[a].push_back(motion.angle_mdeg(static_cast<hal::Axis>(a)));
    const AlignSample s = ctx.sample(RslReading{.seq = ++seq});
    const auto lag = static_cast<int>(ctx.ms_to_ticks(rig.config.rsl_lag_ms));
    for (int a = 0; a < 2; ++a) {
      const int at = static_cast<int>(full[a].size()) - 1 - lag;
      ASSERT_EQ(s.q_mdeg[a], at >= 0 ? full[a][static_cast<std::size_t>(at)] : 0) << "tick " << t << " axis " << a;
    }
  }
}

// A step beyond 32.767 deg in one tick (the encoders' first reading, far
// from the history's start at 0) restarts that axis's history at the new
// angle: the samples read it at every lag until the mount moves.
TEST(AngleHistory, AJumpBeyondTheStepRangeRestartsTheHistory) {
  AngleRig rig;
  rig.configure(1000);
  for (int t = 0; t < 10; ++t) rig.ctx.tick();
  FakeMotion& motion = rig.motion;
  AlignContext& ctx = rig.ctx;
  motion.q[0] = 40000.0;  // 40 deg
  motion.q[1] = -32767.0;  // within the range: kept as a step
  ctx.tick();
  const AlignSample s = ctx.sample(RslReading{.seq = 1});
  EXPECT_EQ(s.q_mdeg[0], 40000);
  EXPECT_EQ(s.q_mdeg[1], 0);  // 100 ticks back: before the first reading
}

}  // namespace
}  // namespace aa::fw
