// G.826 counts binned into UTC-aligned 15-minute and 24-hour intervals from
// the simulator's cumulative once-a-second records.
#include "aa/gw/pm_bins.hpp"

#include <gtest/gtest.h>

namespace aa::gw {
namespace {

constexpr int64_t kDay = 1'766'102'400;  // 2025-12-19 00:00:00 UTC

aamsg::link_quality_t sample(int64_t utime_s, int32_t es, int32_t ses, int32_t bbe, int32_t uas) {
  aamsg::link_quality_t m{};
  m.utime = utime_s * 1'000'000;
  m.es = es;
  m.ses = ses;
  m.bbe = bbe;
  m.uas = uas;
  return m;
}

TEST(PmBin, RollsAtUtcQuarterHours) {
  PmBin bin(900);
  bin.add({1, 0, 5, 0}, kDay + 899);
  EXPECT_EQ(bin.current_start_s(), kDay);
  EXPECT_FALSE(bin.previous());
  bin.add({1, 1, 2, 0}, kDay + 900);
  EXPECT_EQ(bin.current_start_s(), kDay + 900);
  ASSERT_TRUE(bin.previous());
  EXPECT_EQ(*bin.previous(), (G826Counts{1, 0, 5, 0}));
  EXPECT_EQ(bin.current(), (G826Counts{1, 1, 2, 0}));
}

TEST(PmBin, AQuietIntervalInBetweenLeavesAnEmptyPreviousBin) {
  PmBin bin(900);
  bin.add({3, 0, 0, 0}, kDay + 10);
  bin.roll(kDay + 2 * 900 + 5);
  ASSERT_TRUE(bin.previous());
  EXPECT_EQ(*bin.previous(), G826Counts{});
  EXPECT_EQ(bin.current(), G826Counts{});
}

TEST(G826Tracker, BinsTheIncrementsOfTheCumulativeCounts) {
  G826Tracker t;
  t.on_sample(sample(1, 0, 0, 0, 0), kDay + 898);
  t.on_sample(sample(2, 1, 0, 4, 0), kDay + 899);
  t.on_sample(sample(3, 2, 1, 4, 0), kDay + 900);
  t.on_sample(sample(4, 2, 1, 4, 1), kDay + 901);
  EXPECT_EQ(*t.total(), (G826Counts{2, 1, 4, 1}));
  EXPECT_EQ(*t.bin_15min().previous(), (G826Counts{1, 0, 4, 0}));
  EXPECT_EQ(t.bin_15min().current(), (G826Counts{1, 1, 0, 1}));
  EXPECT_EQ(t.bin_24h().current(), (G826Counts{2, 1, 4, 1}));
  EXPECT_FALSE(t.bin_24h().previous());
}

TEST(G826Tracker, JoiningARunLateCountsNothingBeforeANewRunCountsFromZero) {
  G826Tracker t;
  t.on_sample(sample(500, 40, 10, 900, 30), kDay + 100);  // the run began before the gateway saw it
  EXPECT_EQ(t.bin_15min().current(), G826Counts{});
  EXPECT_EQ(*t.total(), (G826Counts{40, 10, 900, 30}));
  t.on_sample(sample(501, 41, 10, 900, 30), kDay + 101);
  EXPECT_EQ(t.bin_15min().current(), (G826Counts{1, 0, 0, 0}));
  t.on_sample(sample(1, 1, 1, 7, 0), kDay + 102);  // the simulator restarted: its first second counts
  EXPECT_EQ(t.bin_15min().current(), (G826Counts{2, 1, 7, 0}));
  EXPECT_EQ(*t.total(), (G826Counts{1, 1, 7, 0}));
}

}  // namespace
}  // namespace aa::gw
