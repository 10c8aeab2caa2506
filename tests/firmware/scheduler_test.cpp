// The cooperative scheduler: which task runs in which tick, in what order, and
// what the cycle counter says about each task's work.
#include "aa/fw/scheduler.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "aa/hal_testing/fakes.hpp"

namespace aa::fw {
namespace {

// A cycle counter the test sets by hand; tasks "burn" time by advancing it.
using FakeCycles = hal_testing::FakeCycleCounter;

constexpr std::size_t kSlots = 6;

// The owner: every task records (tick, slot) and burns what the test set for
// its slot in this run.
struct Owner {
  FakeCycles* cycles = nullptr;
  const uint32_t* tick = nullptr;  // the test's own tick number at the call
  std::array<uint32_t, kSlots> burn_cycles{};
  std::array<uint32_t, kSlots> runs{};
  std::array<uint32_t, kSlots> last_tick{};
  std::vector<std::pair<uint32_t, std::size_t>> log;
  bool keep_log = false;

  void record(std::size_t slot) {
    ++runs[slot];
    last_tick[slot] = *tick;
    if (keep_log) log.emplace_back(*tick, slot);
    cycles->advance(burn_cycles[slot]);
  }
  void t0() { record(0); }
  void t1() { record(1); }
  void t2() { record(2); }
  void t3() { record(3); }
  void t4() { record(4); }
  void t5() { record(5); }
};

// Periods and offsets of the firmware's own table (1/0, 10/3, 50/7) and
// others, among them offsets at or above 2^32 mod period (see the offset
// regression test further down).
const std::array<Task<Owner>, kSlots> kTable = {{
    {"every", &Owner::t0, 1, 0, 200},
    {"commands", &Owner::t1, 10, 3, 300},
    {"telemetry", &Owner::t2, 50, 7, 400},
    {"seven", &Owner::t3, 7, 5, 100},      // 2^32 mod 7 = 4 <= 5
    {"pow2", &Owner::t4, 64, 63, 100},     // divides 2^32
    {"prime", &Owner::t5, 997, 970, 100},  // 2^32 mod 997 = 966 <= 970
}};

// Expected runs of a task in ticks [0, ticks): t >= offset, (t - offset) % period == 0.
uint32_t expected_runs(uint32_t ticks, uint32_t period, uint32_t offset) {
  return ticks <= offset ? 0 : (ticks - offset - 1) / period + 1;
}

struct Fixture {
  FakeCycles cycles{168};
  uint32_t tick = 0;
  Owner owner;
  Fixture() {
    owner.cycles = &cycles;
    owner.tick = &tick;
  }
};

TEST(Scheduler, PeriodsAndOffsetsGiveExactRunCountsOver10000Ticks) {
  Fixture f;
  f.owner.keep_log = true;
  Scheduler<Owner, kSlots> s(f.owner, kTable, f.cycles);
  for (f.tick = 0; f.tick < 10000; ++f.tick) {
    ASSERT_EQ(s.tick(), f.tick);
    s.run_tick();
  }
  EXPECT_EQ(s.tick(), 10000u);
  for (std::size_t i = 0; i < kSlots; ++i) {
    const uint32_t want = expected_runs(10000, kTable[i].period_ticks, kTable[i].offset_ticks);
    EXPECT_EQ(f.owner.runs[i], want) << kTable[i].name;
    EXPECT_EQ(s.stats()[i].runs, want) << kTable[i].name;
  }
  // Each run in exactly the right tick: first at the offset, then every period.
  std::array<int64_t, kSlots> previous;
  previous.fill(-1);
  for (const auto& [tick, slot] : f.owner.log) {
    const Task<Owner>& task = kTable[slot];
    if (previous[slot] < 0) {
      EXPECT_EQ(tick, task.offset_ticks) << task.name;
    } else {
      EXPECT_EQ(tick - previous[slot], task.period_ticks) << task.name << " at " << tick;
    }
    previous[slot] = tick;
  }
}

TEST(Scheduler, TasksDueInTheSameTickRunInTableOrder) {
  Fixture f;
  f.owner.keep_log = true;
  Scheduler<Owner, kSlots> s(f.owner, kTable, f.cycles);
  for (f.tick = 0; f.tick < 20000; ++f.tick) s.run_tick();
  ASSERT_FALSE(f.owner.log.empty());
  int ticks_with_several = 0;
  for (std::size_t k = 1; k < f.owner.log.size(); ++k) {
    const auto& [tick_a, slot_a] = f.owner.log[k - 1];
    const auto& [tick_b, slot_b] = f.owner.log[k];
    ASSERT_LE(tick_a, tick_b);
    if (tick_a == tick_b) {
      EXPECT_LT(slot_a, slot_b) << "tick " << tick_a;
      ++ticks_with_several;
    }
  }
  EXPECT_GT(ticks_with_several, 4000);  // the test has collisions to check
  // Tick 103: (103 - 3) % 10 == 0, (103 - 7) % 50 == 46, (103 - 5) % 7 == 0,
  // (103 - 63) % 64 == 40, 103 < 970: every, commands, seven.
  std::vector<std::size_t> at_103;
  for (const auto& [tick, slot] : f.owner.log) {
    if (tick == 103) at_103.push_back(slot);
  }
  EXPECT_EQ(at_103, (std::vector<std::size_t>{0, 1, 3}));
}

TEST(Scheduler, MeasuresEachTasksWorkMaxAndOverruns) {
  Fixture f;
  Scheduler<Owner, kSlots> s(f.owner, kTable, f.cycles);
  // Whole microseconds at 168 cycles/us.
  const auto us = [](uint32_t n) { return n * 168u; };
  f.owner.burn_cycles = {us(150), us(300), us(10), 0, 0, 0};
  for (f.tick = 0; f.tick < 100; ++f.tick) s.run_tick();
  // Tick 100: "every" over its 200 us budget once.
  f.owner.burn_cycles[0] = us(201);
  s.run_tick();
  ++f.tick;
  // Tick 101: "every" exactly at its budget: not an overrun.
  f.owner.burn_cycles[0] = us(200);
  s.run_tick();
  ++f.tick;
  f.owner.burn_cycles[0] = us(150);
  // Ticks 102..: "commands" (runs at 103, 113, ...) over its 300 us budget twice.
  for (; f.tick < 130; ++f.tick) {
    f.owner.burn_cycles[1] = (f.tick == 103 || f.tick == 123) ? us(450) : us(300);
    s.run_tick();
  }
  const auto& st = s.stats();
  EXPECT_EQ(st[0].runs, 130u);
  EXPECT_EQ(st[0].max_us, 201u);
  EXPECT_EQ(st[0].overruns, 1u);
  EXPECT_EQ(st[1].runs, 13u);
  EXPECT_EQ(st[1].max_us, 450u);
  EXPECT_EQ(st[1].overruns, 2u);
  EXPECT_EQ(st[2].max_us, 10u);
  EXPECT_EQ(st[2].overruns, 0u);
  EXPECT_EQ(st[3].max_us, 0u);
  EXPECT_EQ(st[3].overruns, 0u);
  // The longest tick: 103 or 123 ("every" 150 + "commands" 450 = 600 us; tick
  // 107 has "telemetry" but not "commands"); tick 100 had 201 + 0.
  EXPECT_EQ(s.max_tick_us(), 600u);
}

TEST(Scheduler, MaxTickIsTheSumOfTheTasksInTheWorstTick) {
  Fixture f;
  Scheduler<Owner, kSlots> s(f.owner, kTable, f.cycles);
  f.owner.burn_cycles = {168 * 20, 168 * 30, 168 * 40, 168 * 5, 168 * 7, 168 * 11};
  for (f.tick = 0; f.tick < 10000; ++f.tick) s.run_tick();
  // Worst tick: "every" + "commands" + "telemetry" together (t = 3 mod 10 and 7 mod 50:
  // 157, 207, ...) and possibly "seven", "pow2", "prime" -- find it by brute force.
  uint32_t worst = 0;
  for (uint32_t t = 0; t < 10000; ++t) {
    uint32_t sum = 0;
    for (std::size_t i = 0; i < kSlots; ++i) {
      if (t >= kTable[i].offset_ticks && (t - kTable[i].offset_ticks) % kTable[i].period_ticks == 0) {
        sum += f.owner.burn_cycles[i] / 168;
      }
    }
    worst = std::max(worst, sum);
  }
  EXPECT_EQ(s.max_tick_us(), worst);
  EXPECT_GE(worst, 60u);  // at least "every" + "telemetry" + "seven" or so
}

TEST(Scheduler, CycleCounterWrapInsideATaskIsMeasuredRight) {
  Fixture f;
  f.cycles = FakeCycles{168, std::numeric_limits<uint32_t>::max() - 1000};  // wraps during the first task
  Scheduler<Owner, kSlots> s(f.owner, kTable, f.cycles);
  f.owner.burn_cycles = {168 * 250, 0, 0, 0, 0, 0};
  s.run_tick();
  EXPECT_EQ(s.stats()[0].max_us, 250u);
  EXPECT_EQ(s.stats()[0].overruns, 1u);
  EXPECT_EQ(s.max_tick_us(), 250u);
}

TEST(Scheduler, HostCounterRateGivesMicroseconds) {
  // 1000 cycles/us (the host's nanosecond clock): 1999 ns is 1 us (whole microseconds).
  FakeCycles cycles{1000};
  uint32_t tick = 0;
  Owner owner;
  owner.cycles = &cycles;
  owner.tick = &tick;
  Scheduler<Owner, kSlots> s(owner, kTable, cycles);
  owner.burn_cycles = {1999, 0, 0, 0, 0, 0};
  s.run_tick();
  EXPECT_EQ(s.stats()[0].max_us, 1u);
  EXPECT_EQ(s.stats()[0].runs, 1u);
  EXPECT_EQ(s.stats()[1].runs, 0u);
}

// The tick number wraps after 2^32 ticks (it cannot be preset): this runs
// all 2^32 + 300 of them with one task whose period divides 2^32, so its
// phase is the same after the wrap: every run is exactly one period after the
// last, counted in 64 bits by the test.
struct WrapOwner {
  const uint64_t* now = nullptr;
  uint64_t runs = 0;
  uint64_t last = 0;
  uint64_t bad_gaps = 0;
  void run() {
    if (runs > 0 && *now - last != (uint64_t{1} << 30)) ++bad_gaps;
    last = *now;
    ++runs;
  }
};

const std::array<Task<WrapOwner>, 1> kWrapTable = {{
    {"2^30", &WrapOwner::run, 1u << 30, 123, 100},
}};

TEST(Scheduler, TickCounterWrapKeepsAPeriodThatDivides2To32) {
  FakeCycles cycles{168};
  WrapOwner owner;
  uint64_t now = 0;
  owner.now = &now;
  Scheduler<WrapOwner, 1> s(owner, kWrapTable, cycles);
  const uint64_t total = (uint64_t{1} << 32) + 300;
  for (now = 0; now < total; ++now) s.run_tick();
  EXPECT_EQ(s.tick(), 300u);  // wrapped
  EXPECT_EQ(owner.bad_gaps, 0u);
  // 123 + k 2^30 for k = 0..4: the fifth is tick 2^32 + 123, after the wrap.
  EXPECT_EQ(owner.runs, 5u);
  EXPECT_EQ(owner.last, (uint64_t{1} << 32) + 123);
  EXPECT_EQ(s.stats()[0].runs, 5u);
}

// Regression: with the due test (tick - offset) % period in uint32, before
// the first offset tick tick - offset wrapped to 2^32 - (offset - tick), a
// multiple of the period when offset - tick == 2^32 mod period: a task with
// period 7 and offset 5 (2^32 mod 7 = 4) ran at tick 1, four ticks before its
// first due tick 5, and a 3/1 task at tick 0. Offsets below the period must
// first run at the offset and then every period.
struct EarlyOwner {
  std::vector<uint32_t> ticks;
  const uint32_t* tick = nullptr;
  void run() { ticks.push_back(*tick); }
};
const std::array<Task<EarlyOwner>, 2> kEarlyTable = {{
    {"seven_at_5", &EarlyOwner::run, 7, 5, 100},
    {"three_at_1", &EarlyOwner::run, 3, 1, 100},  // 2^32 mod 3 = 1: would run at tick 0
}};

TEST(Scheduler, TaskWithOffsetFirstRunsAtItsOffsetWhenPeriodDoesNotDivide2To32) {
  FakeCycles cycles{168};
  EarlyOwner owner;
  uint32_t tick = 0;
  owner.tick = &tick;
  Scheduler<EarlyOwner, 2> s(owner, kEarlyTable, cycles);
  for (tick = 0; tick < 30; ++tick) s.run_tick();
  // Expected: 7/5 at 5, 12, 19, 26; 3/1 at 1, 4, 7, ..., 28.
  std::vector<uint32_t> want;
  for (uint32_t t = 0; t < 30; ++t) {
    if (t >= 5 && (t - 5) % 7 == 0) want.push_back(t);
    if (t >= 1 && (t - 1) % 3 == 0) want.push_back(t);
  }
  EXPECT_EQ(owner.ticks, want);
  EXPECT_EQ(s.stats()[0].runs, 4u);
  EXPECT_EQ(s.stats()[1].runs, 10u);
}

}  // namespace
}  // namespace aa::fw
