#include "aa/sil/alignment_metrics.hpp"

#include <algorithm>
#include <cmath>

namespace aa::sil {

double pointing_loss_db(const sim::World& world) {
  return std::max(0.0, world.antenna().peak_gain_dbi() - world.truth().rx_gain_dbi);
}

void HarmMeter::observe(const sim::World& world, fw::AlignMode mode) {
  const auto& t = world.truth();
  const bool operator_owned = mode == fw::AlignMode::hold || mode == fw::AlignMode::manual;
  const bool left_monitor = last_mode_ == fw::AlignMode::monitor && mode != fw::AlignMode::monitor;
  if (!have_hold_ || operator_owned || left_monitor) {
    have_hold_ = true;
    q_hold_deg_[0] = t.q_deg[0];
    q_hold_deg_[1] = t.q_deg[1];
  }
  last_mode_ = mode;
  const double threshold_dbm = world.config().link.rx_threshold_dbm;
  // The counterfactual is evaluated only when the link is down (cheap otherwise).
  if (t.rsl_true_dbm < threshold_dbm && world.rsl_at_joints_dbm(q_hold_deg_[0], q_hold_deg_[1]) >= threshold_dbm) {
    self_inflicted_outage_s_ += world.step_s();
  }
}

double HarmMeter::hold_loss_db(const sim::World& world) const {
  return std::max(0.0, world.antenna().peak_gain_dbi() - world.rx_gain_at_joints_dbi(q_hold_deg_[0], q_hold_deg_[1]));
}

bool HarmMeter::harmed(const sim::World& world) const {
  return self_inflicted_outage_s_ > kHarmOutageBoundS || pointing_loss_db(world) > hold_loss_db(world) + kHarmFinalLossDb;
}

void AlignmentMetrics::observe(const sim::World& world, const FirmwareHost& host) {
  const hal_pil::Probe probe = host.probe();
  const auto mode = static_cast<fw::AlignMode>(probe.align_mode);
  harm_.observe(world, mode);
  const double t = world.time_s();
  const bool own_mode = mode != fw::AlignMode::monitor && mode != fw::AlignMode::hold && mode != fw::AlignMode::manual;
  if (own_mode && t < armed_from_s_ && last_mode_ == fw::AlignMode::monitor) ++early_triggers_;
  if (!trigger_s_ && own_mode && t >= armed_from_s_) trigger_s_ = t;
  if (trigger_s_ && pointing_loss_db(world) > tolerance_db_) last_outside_s_ = t;
  if (mode == fw::AlignMode::acquire && last_mode_ != fw::AlignMode::acquire) ++searches_;
  last_mode_ = mode;
  for (int a = 0; a < 2; ++a) {
    if (have_q_) travel_deg_ += std::abs(world.truth().q_deg[a] - last_q_deg_[a]);
    last_q_deg_[a] = world.truth().q_deg[a];
  }
  have_q_ = true;
  for (int a = 0; a < 2; ++a) {
    const double target = probe.target_raw[a] / 65536.0;
    const double q = world.truth().q_deg[a];
    if (!have_target_[a] || target != target_deg_[a]) {
      have_target_[a] = true;
      target_deg_[a] = target;
      move_start_deg_[a] = q;
    }
    const double direction = target_deg_[a] >= move_start_deg_[a] ? 1.0 : -1.0;
    const bool wants_drive = (probe.flags & (hal_pil::kProbeWantsDrive << a)) != 0;
    const bool in_position = (probe.flags & (hal_pil::kProbeInPosition << a)) != 0;
    if (wants_drive || in_position) {
      max_overshoot_deg_ = std::max(max_overshoot_deg_, (q - target_deg_[a]) * direction);
    }
  }
}

AlignmentOutcome AlignmentMetrics::finish(const sim::World& world, const FirmwareHost& host) const {
  AlignmentOutcome r;
  const hal_pil::Probe probe = host.probe();
  const auto mode = static_cast<fw::AlignMode>(probe.align_mode);
  r.trigger_time_s = trigger_s_;
  r.early_triggers = early_triggers_;
  r.ended_in = fw::align_mode_name(mode);
  r.final_loss_db = pointing_loss_db(world);
  r.final_loss_vs_best_db = r.final_loss_db;
  r.far_end_loss_db = world.truth().far_loss_db;
  r.beyond_mount_alarm = (probe.flags & hal_pil::kProbeBeyondMount) != 0;
  r.fade = (probe.flags & hal_pil::kProbeFade) != 0;
  const double best_rsl_dbm = world.link().rsl_dbm(world.antenna().gain_dbi(0.0), world.truth().rain_rate_mm_h, world.truth().far_loss_db);
  r.rsl_shortfall_db = best_rsl_dbm - world.truth().rsl_true_dbm;
  r.self_inflicted_outage_s = harm_.self_inflicted_outage_s();
  r.hold_loss_db = harm_.hold_loss_db(world);
  r.q_hold_deg[0] = harm_.q_hold_deg(0);
  r.q_hold_deg[1] = harm_.q_hold_deg(1);
  r.harmed = harm_.harmed(world);
  r.max_overshoot_deg = max_overshoot_deg_;
  r.alignments = static_cast<int>(probe.alignments);
  r.searches = searches_;
  r.travel_deg = travel_deg_;
  const bool settled = mode == fw::AlignMode::monitor;
  r.sidelobe_lock = settled && world.truth().pointing_error_deg > world.antenna().first_null_deg();
  if (trigger_s_ && r.final_loss_db <= tolerance_db_ && settled) {
    r.realign_time_s = std::max(0.0, last_outside_s_ - *trigger_s_);
  }
  if (r.harmed) {
    r.outcome = "harmed";
  } else if (mode == fw::AlignMode::fault) {
    r.outcome = "fault";
  } else if (!trigger_s_) {
    r.outcome = "no_trigger";
  } else if (r.realign_time_s) {
    r.outcome = "realigned";
  } else {
    r.outcome = "failed";
  }
  return r;
}

}  // namespace aa::sil
