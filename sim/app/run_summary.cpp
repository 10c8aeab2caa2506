#include "run_summary.hpp"

#include <algorithm>

#include "aa/hal/channels.hpp"
#include "aamsg/command_ack_t.hpp"
#include "aamsg/fault_event_t.hpp"
#include "aamsg/servo_status_t.hpp"
#include "output_file.hpp"

namespace aa::sim {

RunSummary::RunSummary(const ScenarioConfig& config)
    : step_s_(config.sim.step_s), rx_threshold_dbm_(config.link.rx_threshold_dbm) {}

void RunSummary::observe(const PlantTruth& t) {
  if (t.rsl_true_dbm < rx_threshold_dbm_) outage_s_ += step_s_;
  min_rsl_dbm_ = std::min(min_rsl_dbm_, t.rsl_true_dbm);
  max_pointing_error_deg_ = std::max(max_pointing_error_deg_, t.pointing_error_deg);
}

void RunSummary::observe_frame(const hal_sim::Frame& frame) {
  const int len = static_cast<int>(frame.bytes.size());
  if (frame.channel == static_cast<uint8_t>(hal::Channel::command_ack)) {
    aamsg::command_ack_t ack;
    if (ack.decode(frame.bytes.data(), 0, len) < 0) return;
    (ack.result == aamsg::command_ack_t::RESULT_ACCEPTED  ? commands_accepted_
     : ack.result == aamsg::command_ack_t::RESULT_BUSY ? commands_busy_
                                                       : commands_rejected_)++;
  } else if (frame.channel == static_cast<uint8_t>(hal::Channel::fault_event)) {
    aamsg::fault_event_t e;
    if (e.decode(frame.bytes.data(), 0, len) < 0) return;
    faults_.push_back({{"t_s", static_cast<double>(e.utime) / 1e6}, {"kind", e.reason}, {"raised", e.raised != 0},
                       {"axis", e.axis}, {"detail", e.detail}});
  } else if (frame.channel == static_cast<uint8_t>(hal::Channel::servo_status)) {
    aamsg::servo_status_t status;
    if (status.decode(frame.bytes.data(), 0, len) >= 0) firmware_tick_work_max_us_ = status.tick_work_max_us;
  }
}

void RunSummary::set_alignment(const sil::AlignmentOutcome& a) {
  nlohmann::ordered_json head = {
      {"outcome", a.outcome},
      {"trigger_time_s", a.trigger_time_s ? nlohmann::json(*a.trigger_time_s) : nlohmann::json(nullptr)},
      {"early_triggers", a.early_triggers},
      {"realign_time_s", a.realign_time_s ? nlohmann::json(*a.realign_time_s) : nlohmann::json(nullptr)},
      {"final_loss_db", a.final_loss_db},
      {"final_loss_vs_best_db", a.final_loss_vs_best_db},
      {"far_end_loss_db", a.far_end_loss_db},
      {"rsl_shortfall_db", a.rsl_shortfall_db},
      {"beyond_mount_alarm", a.beyond_mount_alarm},
      {"fade", a.fade},
      {"self_inflicted_outage_s", a.self_inflicted_outage_s},
      {"harmed", a.harmed},
      {"hold_loss_db", a.hold_loss_db},
      {"q_hold_deg", {a.q_hold_deg[0], a.q_hold_deg[1]}},
      {"max_overshoot_deg", a.max_overshoot_deg},
      {"sidelobe_lock", a.sidelobe_lock},
      {"alignments", a.alignments},
      {"searches", a.searches},
      {"travel_deg", a.travel_deg},
      {"ended_in", a.ended_in},
  };
  for (auto& [key, value] : json_.items()) {
    if (!head.contains(key)) head[key] = value;
  }
  json_ = head;
}

void RunSummary::set_quality(const plant::G826Counts& counts) {
  json_["uas_s"] = counts.uas;
  json_["es_s"] = counts.es;
  json_["ses_s"] = counts.ses;
  json_["bbe"] = counts.bbe;
}

void RunSummary::set_command_losses(uint32_t commands_lost, std::size_t commands_unread, uint64_t lcm_datagrams_dropped) {
  json_["commands_lost"] = commands_lost;
  json_["commands_unread"] = commands_unread;
  json_["lcm_datagrams_dropped"] = lcm_datagrams_dropped;
}

void RunSummary::finish(const World& world, double wall_s) {
  const auto& t = world.truth();
  json_ = {
      {"scenario", world.config().source},
      {"seed", world.config().sim.seed},
      {"hpbw_deg", world.antenna().hpbw_deg()},  // our dish's half-power beamwidth: campaigns map against it
      {"duration_s", t.t_s},
      {"final_q_deg", {t.q_deg[0], t.q_deg[1]}},
      {"final_pointing_error_deg", t.pointing_error_deg},
      {"final_loss_db", world.antenna().peak_gain_dbi() - t.rx_gain_dbi},
      {"final_rsl_dbm", t.rsl_true_dbm},
      {"far_end_loss_db", t.far_loss_db},
      {"min_rsl_dbm", min_rsl_dbm_},
      {"max_pointing_error_deg", max_pointing_error_deg_},
      {"relay_switches", t.relay_transfers},
      {"hot_switches", t.hot_switches},
      {"hard_stop_contacts", t.hard_stop_contacts},
      {"past_soft_limit_s", t.past_soft_limit_s},
      {"peak_motor_current_a", t.peak_motor_current_a},
      {"faults", faults_},
      {"outage_s", outage_s_},
      {"commands_accepted", commands_accepted_},
      {"commands_rejected", commands_rejected_},
      {"commands_busy", commands_busy_},
      {"commands_lost", 0},
      {"commands_unread", 0},
      {"lcm_datagrams_dropped", 0},
      // Figures of the host's clock: they differ from run to run. Everything
      // else is the same for the same scenario and seed, byte for byte.
      {"host",
       {{"firmware_tick_work_max_us", firmware_tick_work_max_us_},
        {"wall_s", wall_s},
        {"sim_speed_x", wall_s > 0 ? t.t_s / wall_s : 0.0}}},
  };
}

namespace {

// Worst, median and 99th percentile of a task's work per run, in cycle-counter units.
nlohmann::ordered_json work_figures(std::vector<uint32_t> runs) {
  if (runs.empty()) return {{"runs", 0}};
  std::sort(runs.begin(), runs.end());
  const auto at = [&](double q) { return runs[static_cast<std::size_t>(q * static_cast<double>(runs.size() - 1))]; };
  return {{"runs", runs.size()}, {"median", at(0.5)}, {"p99", at(0.99)}, {"worst", runs.back()}};
}

}  // namespace

void RunSummary::set_pil(const pil::LinkStats& s) {
  static constexpr const char* kTasks[hal_pil::kTaskSlots] = {"servo", "align", "commands", "telemetry"};
  nlohmann::ordered_json tasks;
  for (std::size_t i = 0; i < hal_pil::kTaskSlots; ++i) tasks[kTasks[i]] = work_figures(s.task_cycles[i]);
  tasks["tick"] = work_figures(s.tick_cycles);  // all tasks of one tick together
  json_["pil"] = {
      {"requests", s.requests},
      {"replies", s.replies},
      {"telemetry_frames", s.telemetry_frames},
      {"bytes_to_image", s.bytes_to_image},
      {"bytes_from_image", s.bytes_from_image},
      {"lost_requests", s.lost_requests},
      {"lost_replies", s.lost_replies},
      {"host_rx_errors", s.host_rx_errors},
      {"image_rx_errors", s.image_rx_errors},
      {"sequence_errors", s.sequence_errors},
      {"telemetry_missing", s.telemetry_missing},
      {"corrupted_on_purpose", s.corrupted_on_purpose},
      {"link_ok", s.lost_requests + s.lost_replies + s.host_rx_errors + s.image_rx_errors + s.sequence_errors +
                      s.telemetry_missing == 0},
      {"wall_s", s.wall_s},
      {"requests_per_s", s.wall_s > 0 ? static_cast<double>(s.requests) / s.wall_s : 0.0},
      // The image's timer: 25 counts per virtual us; one count = 40 instructions (qemu -icount shift=0).
      {"task_work_timer_counts", tasks},
      {"timer_counts_per_us", s.image_cycles_per_us},
      {"stack_high_water_bytes", s.stack_high_water_bytes},
      {"stack_size_bytes", s.stack_size_bytes},
  };
}

void RunSummary::print(std::FILE* out) const {
  std::fprintf(out, "summary:\n");
  for (const auto& [key, value] : json_.items()) std::fprintf(out, "  %-26s %s\n", key.c_str(), value.dump().c_str());
}

void RunSummary::mark_interrupted() { json_["outcome"] = "interrupted"; }

void RunSummary::write_json(const std::string& path) const {
  OutputFile out(path, "the summary");
  out.write(json_.dump(2) + '\n');
  out.close();
}

}  // namespace aa::sim
