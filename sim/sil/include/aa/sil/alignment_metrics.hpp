#pragma once
// How an alignment went, judged from the plant's truth (which the firmware
// never sees) and the firmware's own state: the figures of aa-sim's summary
// and of aa-bench align.
#include <optional>
#include <string>

#include "aa/sil/firmware_host.hpp"
#include "aa/sim/world.hpp"

namespace aa::sil {

// A self-inflicted outage longer than this harms the link. One second is one
// G.826 severely errored second at most; ten in a row make the link
// unavailable (ITU-T G.826 annex A), so 1 s stays an order of magnitude
// inside what the link's users would see as an outage, while a probe that
// brushes the threshold for a few readings is not counted as harm.
inline constexpr double kHarmOutageBoundS = 1.0;
// The run ended worse than not moving would have left it by more than this
// (pointing loss, dB): the 0.5 dB the peak-up is allowed to miss by (issue 9:
// 95th percentile of the final loss).
inline constexpr double kHarmFinalLossDb = 0.5;

// What the firmware's own motion did to the link, against the counterfactual
// of not moving: the joints held at q_hold, where they were when the
// supervisor last left monitor (or at the start), under the same base
// rotation, rain and far end. Operator moves (manual, hold) are not the
// firmware's: q_hold follows the joints there.
class HarmMeter {
 public:
  // After every world step, with the supervisor's mode.
  void observe(const sim::World& world, fw::AlignMode mode);
  // Time the true RSL was below link.rx_threshold_dbm while it would have
  // been at or above it with the joints at q_hold, s.
  double self_inflicted_outage_s() const { return self_inflicted_outage_s_; }
  double q_hold_deg(int axis) const { return q_hold_deg_[axis]; }
  // Pointing loss the link would have now with the joints at q_hold, dB.
  double hold_loss_db(const sim::World& world) const;
  // Outage beyond kHarmOutageBoundS, or a final pointing loss more than
  // kHarmFinalLossDb worse than hold_loss_db now.
  bool harmed(const sim::World& world) const;

 private:
  bool have_hold_ = false;
  double q_hold_deg_[2] = {0.0, 0.0};
  fw::AlignMode last_mode_ = fw::AlignMode::monitor;
  double self_inflicted_outage_s_ = 0.0;
};

struct AlignmentOutcome {
  // realigned | failed | no_trigger | fault | harmed (harm is judged first:
  // a run that harmed the link is "harmed" whatever else it did).
  std::string outcome = "no_trigger";
  std::optional<double> trigger_time_s;  // first time the supervisor left monitor (from armed_from_s)
  int early_triggers = 0;                // times it left monitor before armed_from_s
  std::string ended_in = "monitor";      // the supervisor's mode at the end (fw::align_mode_name)
  std::optional<double> realign_time_s;  // trigger until the pointing loss is within 1 dB of the best and stays
  double final_loss_db = 0.0;            // pointing loss at the end (peak gain - gain towards the far end)
  // Against the best RSL achievable given the far end's state (our dish on
  // its peak, same rain and far end): this end's share, which is our pointing
  // loss, stated so; the far end's share, which this end cannot fix; and the
  // shortfall of the final true RSL below that best.
  double final_loss_vs_best_db = 0.0;
  double far_end_loss_db = 0.0;
  double rsl_shortfall_db = 0.0;
  bool beyond_mount_alarm = false;       // the firmware's verdict at the end: on its own peak, the loss lies beyond it
  bool fade = false;                     // the firmware's verdict at the end: a fade, not chased
  double self_inflicted_outage_s = 0.0;  // see HarmMeter
  double hold_loss_db = 0.0;             // pointing loss at the end with the joints at q_hold
  double q_hold_deg[2] = {0.0, 0.0};
  bool harmed = false;
  double max_overshoot_deg = 0.0;        // the most a joint passed the target of a move it was making
  bool sidelobe_lock = false;            // ended "aligned" outside the main lobe
  int alignments = 0;                    // alignments the supervisor started
  int searches = 0;                      // times it entered acquire
  double travel_deg = 0.0;               // total joint motion, both axes
};

class AlignmentMetrics {
 public:
  // loss_tolerance_db: "realigned" is within this of the best achievable.
  // armed_from_s: the trigger is the first time the supervisor leaves monitor
  // at or after this (a benchmark's disturbance time; an earlier, false,
  // trigger is counted in early_triggers instead).
  explicit AlignmentMetrics(double loss_tolerance_db = 1.0, double armed_from_s = 0.0)
      : tolerance_db_(loss_tolerance_db), armed_from_s_(armed_from_s) {}

  // After every world step.
  void observe(const sim::World& world, const FirmwareHost& host);
  AlignmentOutcome finish(const sim::World& world, const FirmwareHost& host) const;

 private:
  double tolerance_db_;
  double armed_from_s_;
  std::optional<double> trigger_s_;
  int early_triggers_ = 0;
  double last_outside_s_ = 0.0;  // last time the loss was beyond the tolerance, after the trigger
  double target_deg_[2] = {0.0, 0.0};
  double move_start_deg_[2] = {0.0, 0.0};
  bool have_target_[2] = {false, false};
  double max_overshoot_deg_ = 0.0;
  int searches_ = 0;
  fw::AlignMode last_mode_ = fw::AlignMode::monitor;
  double travel_deg_ = 0.0;
  double last_q_deg_[2] = {0.0, 0.0};
  bool have_q_ = false;
  HarmMeter harm_;
};

// Pointing loss of the antenna towards the far end now, dB (>= 0).
double pointing_loss_db(const sim::World& world);

}  // namespace aa::sil
