#pragma once
// Fixed-step cooperative scheduler (ArduPilot's SCHED_TASK idea): one table of
// tasks, each with its period and offset in ticks of the 1 kHz base tick and a
// work budget. run_tick() runs the tasks due in this tick, in table order, and
// measures each one's work with the board's cycle counter.
#include <array>
#include <cstddef>
#include <cstdint>

#include "aa/hal/cycle_counter.hpp"

namespace aa::fw {

template <typename Owner>
struct Task {
  const char* name;
  void (Owner::*run)();
  uint32_t period_ticks;  // > 0: runs when tick % period == offset % period
  uint32_t offset_ticks;  // spreads tasks of the same rate over different ticks
  uint32_t budget_us;     // a run longer than this counts as an overrun
};

struct TaskStats {
  uint32_t runs = 0;
  uint32_t max_us = 0;
  uint32_t overruns = 0;
  uint32_t last_cycles = 0;  // the latest run's work, in cycle-counter units (per-task cost figures)
};

template <typename Owner, std::size_t N>
class Scheduler {
 public:
  Scheduler(Owner& owner, const std::array<Task<Owner>, N>& tasks, const hal::CycleCounter& cycles)
      : owner_(owner), tasks_(tasks), cycles_(cycles) {
    set_due();
  }

  // Runs the tasks due at this tick. The tick number wraps after 2^32 ticks
  // (49.7 days at 1 kHz); a period that does not divide 2^32 then shifts its
  // phase once, which no task depends on.
  void run_tick() {
    const uint32_t tick_start = cycles_.cycles();
    for (std::size_t i = 0; i < N; ++i) {
      const Task<Owner>& task = tasks_[i];
      // Due when tick % period == offset % period: counted down, not divided.
      const bool due = until_due_[i] == 0;
      until_due_[i] = due ? task.period_ticks - 1 : until_due_[i] - 1;
      if (!due) continue;
      const uint32_t start = cycles_.cycles();
      (owner_.*task.run)();
      const uint32_t used = cycles_.cycles() - start;
      const uint32_t used_us = used / cycles_.cycles_per_us();
      TaskStats& s = stats_[i];
      s.last_cycles = used;
      ++s.runs;
      if (used_us > s.max_us) s.max_us = used_us;
      if (used_us > task.budget_us) ++s.overruns;
    }
    const uint32_t tick_us = (cycles_.cycles() - tick_start) / cycles_.cycles_per_us();
    if (tick_us > max_tick_us_) max_tick_us_ = tick_us;
    last_tick_us_ = tick_us;
    ++tick_;
    if (tick_ == 0) set_due();  // wrapped: the phases restart from tick 0
  }

  uint32_t tick() const { return tick_; }
  uint32_t max_tick_us() const { return max_tick_us_; }
  // Work of the latest whole tick (its task runs and the measuring), us.
  uint32_t last_tick_us() const { return last_tick_us_; }
  const std::array<TaskStats, N>& stats() const { return stats_; }
  const std::array<Task<Owner>, N>& tasks() const { return tasks_; }

 private:
  // Ticks from tick_ until each task is due: (offset - tick) mod period.
  void set_due() {
    for (std::size_t i = 0; i < N; ++i) {
      const uint32_t period = tasks_[i].period_ticks;
      const uint32_t phase = tasks_[i].offset_ticks % period;
      const uint32_t now = tick_ % period;
      until_due_[i] = phase >= now ? phase - now : period - (now - phase);
    }
  }

  Owner& owner_;
  const std::array<Task<Owner>, N>& tasks_;
  const hal::CycleCounter& cycles_;
  std::array<TaskStats, N> stats_{};
  uint32_t tick_ = 0;
  uint32_t max_tick_us_ = 0;
  uint32_t last_tick_us_ = 0;
  std::array<uint32_t, N> until_due_{};
};

}  // namespace aa::fw
