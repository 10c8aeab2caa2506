#pragma once
// Figures of a whole run, printed at the end and written by --summary-json.
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "aa/sim/scenario.hpp"
#include "aa/hal_sim/sim_board.hpp"
#include "aa/plant/link_quality.hpp"
#include "aa/pil/pil_link.hpp"
#include "aa/sil/alignment_metrics.hpp"
#include "aa/sim/world.hpp"

namespace aa::sim {

class RunSummary {
 public:
  explicit RunSummary(const ScenarioConfig& config);
  void observe(const PlantTruth& truth);
  void observe_frame(const hal_sim::Frame& frame);
  void set_alignment(const sil::AlignmentOutcome& outcome);
  void set_quality(const plant::G826Counts& counts);
  // Command frames lost before the firmware read them (its port's count, the
  // dropped datagrams included), those still unread when the run ended, and
  // the datagrams the LCM socket dropped.
  void set_command_losses(uint32_t commands_lost, std::size_t commands_unread, uint64_t lcm_datagrams_dropped);
  void finish(const World& world, double wall_s);
  // Under --board qemu: the link's counts, and the image's work per task.
  void set_pil(const pil::LinkStats& stats);
  // A run stopped by SIGINT or SIGTERM: outcome "interrupted", whatever the alignment's was.
  void mark_interrupted();
  void print(std::FILE* out) const;
  void write_json(const std::string& path) const;  // a write error throws, naming the file

 private:
  double step_s_;
  double rx_threshold_dbm_;
  double outage_s_ = 0.0;
  double min_rsl_dbm_ = 1e9;
  double max_pointing_error_deg_ = 0.0;
  int commands_accepted_ = 0;
  int commands_rejected_ = 0;
  int commands_busy_ = 0;
  int firmware_tick_work_max_us_ = -1;  // -1: no firmware ran
  nlohmann::ordered_json faults_ = nlohmann::json::array();  // fault events, as the firmware sent them
  nlohmann::ordered_json json_;
};

}  // namespace aa::sim
