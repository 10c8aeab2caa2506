#include "aa/sil/service_ledger.hpp"

#include <algorithm>
#include <iterator>
#include <utility>

namespace aa::sil {

void ServiceLedger::add_cause(std::string label, double start_s, double end_s) {
  CauseRecord r;
  r.label = std::move(label);
  r.start_s = start_s;
  r.end_s = end_s;
  // Kept in order of end: observe() walks only the ended, unserved ones.
  const auto at = std::upper_bound(causes_.begin(), causes_.end(), end_s,
                                   [](double t_s, const CauseRecord& c) { return t_s < c.end_s; });
  causes_.insert(at, std::move(r));
  spans_.clear();
  for (const CauseRecord& c : causes_) spans_.push_back({c.start_s, c.end_s});
  std::sort(spans_.begin(), spans_.end(), [](const Span& a, const Span& b) { return a.start_s < b.start_s; });
  std::size_t kept = 0;
  for (const Span& span : spans_) {
    if (kept > 0 && span.start_s <= spans_[kept - 1].end_s) {
      spans_[kept - 1].end_s = std::max(spans_[kept - 1].end_s, span.end_s);
    } else {
      spans_[kept++] = span;
    }
  }
  spans_.resize(kept);
}

bool ServiceLedger::cause_at(double t_s) const {
  const auto after = std::upper_bound(spans_.begin(), spans_.end(), t_s,
                                      [](double t, const Span& span) { return t < span.start_s; });
  return after != spans_.begin() && t_s < std::prev(after)->end_s;
}

void ServiceLedger::observe(const ServiceSample& s) {
  const bool plant_cause = cause_at(s.t_s);
  const bool any_cause = plant_cause || s.awaiting_look;
  const bool down = s.rsl_dbm < s.threshold_dbm;
  const double clearly_up_dbm = s.threshold_dbm + kThresholdEdgeDb;
  const bool self_inflicted = down && s.hold_rsl_dbm >= clearly_up_dbm;
  const bool idle_blame = down && s.supervisor_idle && s.rsl_dbm + s.pointing_loss_db >= clearly_up_dbm && !any_cause;
  if (self_inflicted || idle_blame) controller_outage_s_ += s.step_s;
  if (self_inflicted) self_inflicted_s_ += s.step_s;
  if (s.awaiting_look && !plant_cause) awaiting_look_s_ += s.step_s;
  while (first_unserved_ < causes_.size() && causes_[first_unserved_].service_s >= 0.0) ++first_unserved_;
  for (std::size_t i = first_unserved_; i < causes_.size() && causes_[i].end_s <= s.t_s; ++i) {
    CauseRecord& r = causes_[i];
    if (r.service_s >= 0.0) continue;
    // Every cause is timed from the moment none remains: a fault whose part
    // works again while the supply is off is not the firmware's to clear yet.
    if (r.clear_s < 0.0) {
      if (plant_cause) continue;
      r.clear_s = s.t_s;
    }
    if (r.out_of_fault_s < 0.0 && !s.in_fault) r.out_of_fault_s = s.t_s;
    if (r.out_of_fault_s >= 0.0 && s.pointing_loss_db <= kAlignedLossDb) r.service_s = s.t_s;
  }
}

double ServiceLedger::worst_fault_outlast_s(double now_s) const {
  double worst_s = 0.0;
  for (const CauseRecord& r : causes_) worst_s = std::max(worst_s, r.fault_outlast_s(now_s));
  return worst_s;
}

}  // namespace aa::sil
