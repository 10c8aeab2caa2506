#pragma once
// The short story of a run, printed as it happens: each scenario event when
// it fires, each time the link crosses the receiver threshold, and when the
// supply comes back after a power loss (as long as it really was off).
#include <cstdio>
#include <vector>

#include "aa/sim/scenario.hpp"
#include "aa/hal_sim/sim_board.hpp"
#include "aa/sim/world.hpp"

namespace aa::sim {

class Timeline {
 public:
  Timeline(const ScenarioConfig& config, std::FILE* out);  // out == nullptr: silent
  void observe(const PlantTruth& truth);
  // Firmware frames: acknowledgements are told, and the relay's transfers.
  void observe_frame(double t_s, const hal_sim::Frame& frame);

 private:
  std::vector<Event> pending_;  // sorted by time, latest first
  double rx_threshold_dbm_;
  double step_s_;
  bool link_down_ = false;
  double change_since_s_ = -1.0;  // when the link state started to differ from the one told
  double change_rsl_dbm_ = 0.0;
  int relay_axis_ = -1;
  double off_since_s_ = -1.0;     // when the supply went off; < 0 while it is on
  std::FILE* out_;
};

}  // namespace aa::sim
