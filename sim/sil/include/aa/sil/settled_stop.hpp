#pragma once
// When a disturbance run may end early: the supervisor, having left its rest
// (triggered) at or after the disturbance, has rested again (monitor, parked
// or fault, with no spoiled probe waiting to be looked at again) with the
// supply on and every event over for longer than settle_s.
// aa-bench envelope ends its runs by this rule, and aa-sim --stop-settled by
// the same object, so that a campaign's aa-sim runs end where the bench's do.
#include "aa/fw/align_types.hpp"

namespace aa::sil {

class SettledStop {
 public:
  // armed_from_s: the disturbance (a rest left before it is no trigger);
  // events_end_s: when the last event is over; settle_s: the rest needed.
  SettledStop(double armed_from_s, double events_end_s, double settle_s)
      : armed_from_s_(armed_from_s), events_end_s_(events_end_s), settle_s_(settle_s) {}

  // After every step, at simulated time t_s: true once the run may end.
  // relook_pending: a probe the level spoiled waits to be looked at again.
  bool observe(double t_s, fw::AlignMode mode, bool relook_pending, bool powered);

 private:
  double armed_from_s_;
  double events_end_s_;
  double settle_s_;
  bool triggered_ = false;
  double quiet_since_s_ = -1.0;  // resting since then (< 0: not resting)
};

}  // namespace aa::sil
