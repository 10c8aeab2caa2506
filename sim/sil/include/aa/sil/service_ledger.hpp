#pragma once
// The service a day of operation gave, judged from the plant's truth (issue
// 11): how long the link was down because of the controller, and, for every
// cause that stopped it (a part that broke, the supply lost), how long the
// firmware stayed in fault and how long it took to give aligned service
// again once the cause had gone.
#include <cstddef>
#include <string>
#include <vector>

namespace aa::sil {

// What the plant and the firmware were doing over one world step.
struct ServiceSample {
  double t_s = 0.0;
  double step_s = 0.0;
  double pointing_loss_db = 0.0;
  double threshold_dbm = 0.0;      // the receiver's
  double rsl_dbm = 0.0;            // true RSL now
  double hold_rsl_dbm = 0.0;       // ... had the joints stayed where the supervisor left monitor (HarmMeter's q_hold)
  bool supervisor_idle = false;    // monitor, parked or fault: nothing under way to bring the beam back
  bool in_fault = false;           // the supervisor in fault mode, or the processor off
  bool awaiting_look = false;      // a latched fault waits for the operator's CLEAR_FAULT
};

// One cause, [start_s, end_s) of plant time, and what followed its end.
struct CauseRecord {
  std::string label;      // e.g. "fault/stall", "power_loss"
  double start_s = 0.0;
  double end_s = 0.0;
  double clear_s = -1.0;    // first instant >= end_s with no plant cause at all (< 0: not yet)
  double out_of_fault_s = -1.0;  // first instant >= clear_s out of fault mode, powered
  double service_s = -1.0;       // first instant >= clear_s out of fault with the pointing loss <= 1 dB

  // How long the fault mode outlasted the cause, s (up to now_s while still
  // in fault); 0 before no cause remained.
  double fault_outlast_s(double now_s) const {
    if (clear_s < 0.0) return 0.0;
    return (out_of_fault_s >= 0.0 ? out_of_fault_s : now_s) - clear_s;
  }
};

class ServiceLedger {
 public:
  static constexpr double kAlignedLossDb = 1.0;  // "aligned service": the pointing loss at most this
  // A link within this of its threshold is errored whatever the mount does
  // (the BER climbs by about a decade per dB there, and the reading's own
  // noise is of that size): an outage is blamed on the controller only when
  // the alternative kept the link up by more than this.
  static constexpr double kThresholdEdgeDb = 1.0;

  // Every cause before the run starts: the ledger never allocates while it runs.
  void add_cause(std::string label, double start_s, double end_s);
  void observe(const ServiceSample& s);
  // Whether a cause is under way at t_s (a part broken, the supply off).
  bool cause_at(double t_s) const;

  // Seconds the link was down because of the controller: its own motion took
  // it down (up with the joints held, by kThresholdEdgeDb), or it sat idle
  // (monitor, parked, fault) with the link down only for the pointing loss
  // (up on the peak, by kThresholdEdgeDb) while no cause remained (no broken
  // part, the supply on, no latched fault awaiting the operator). A bound on
  // the G.826 UAS it caused: every such second is one, or an SES.
  double controller_outage_s() const { return controller_outage_s_; }
  // Of that, the share from the controller's own motion.
  double self_inflicted_s() const { return self_inflicted_s_; }
  // Seconds a latched fault waited for the operator's look with the cause gone.
  double awaiting_look_s() const { return awaiting_look_s_; }
  const std::vector<CauseRecord>& causes() const { return causes_; }
  // The longest time a cause's fault mode outlasted it, s (out_of_fault_s -
  // clear_s; a record still in fault at `now_s` counts up to now_s).
  double worst_fault_outlast_s(double now_s) const;

 private:
  std::vector<CauseRecord> causes_;  // by end_s
  std::size_t first_unserved_ = 0;   // causes_ before it all have their service_s
  struct Span {
    double start_s, end_s;
  };
  std::vector<Span> spans_;           // the causes' union, disjoint, by start
  double controller_outage_s_ = 0.0;
  double self_inflicted_s_ = 0.0;
  double awaiting_look_s_ = 0.0;
};

}  // namespace aa::sil
