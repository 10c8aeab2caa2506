#include "aa/gw/mount_view.hpp"

namespace aa::gw {

const char* outcome_name(RealignOutcome outcome) {
  switch (outcome) {
    case RealignOutcome::realigned: return "realigned";
    case RealignOutcome::not_needed: return "not_needed";
    case RealignOutcome::parked: return "parked";
    case RealignOutcome::aborted: return "aborted";
    case RealignOutcome::fault: return "fault";
  }
  return "unknown";
}

bool alignment_running(int8_t mode) {
  return mode == aamsg::align_status_t::MODE_VERIFY || mode == aamsg::align_status_t::MODE_ACQUIRE ||
         mode == aamsg::align_status_t::MODE_PEAK;
}

std::optional<RealignOutcome> realign_outcome(int8_t from_mode, int8_t to_mode) {
  using A = aamsg::align_status_t;
  if (!alignment_running(from_mode) || alignment_running(to_mode)) return std::nullopt;
  switch (to_mode) {
    // From the peak back to monitoring: on the peak again. From the probe
    // (verify) straight back: the mount was not mispointed.
    case A::MODE_MONITOR: return from_mode == A::MODE_PEAK ? RealignOutcome::realigned : RealignOutcome::not_needed;
    case A::MODE_PARKED: return RealignOutcome::parked;
    case A::MODE_HOLD:
    case A::MODE_MANUAL: return RealignOutcome::aborted;
    case A::MODE_FAULT: return RealignOutcome::fault;
    default: return std::nullopt;
  }
}

void MountView::on_align_event(const aamsg::align_event_t& event) {
  if (const auto outcome = realign_outcome(event.from_mode, event.to_mode)) {
    ++realignments[static_cast<std::size_t>(*outcome)];
  }
}

}  // namespace aa::gw
