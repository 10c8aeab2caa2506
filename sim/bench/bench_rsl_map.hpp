#pragma once
#include <optional>
#include <string>

namespace aa::bench {

struct RslMapOptions {
  std::optional<std::string> scenario;  // default: the built-in default scenario
  double at_s = 0.0;                    // the world's state at this time (slips and rain up to it applied)
  double q1_lo_deg = -10.0, q1_hi_deg = 10.0;
  double q2_lo_deg = -10.0, q2_hi_deg = 10.0;
  double step_deg = 0.1;
  std::string csv_path = "-";
};

// The true, noise-free RSL over a grid of joint angles: the map an
// acquisition's path is drawn on (tools/aa-log path). The world runs with the
// mount still up to at_s, so the slips, rain and far-end turns of the
// scenario up to then are in it. Writes q1_deg,q2_deg,rsl_dbm rows.
int run_rsl_map(const RslMapOptions& options);

}  // namespace aa::bench
