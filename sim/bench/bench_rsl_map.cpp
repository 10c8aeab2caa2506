#include "bench_rsl_map.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "aa/sim/scenario.hpp"
#include "aa/sim/world.hpp"

namespace aa::bench {

int run_rsl_map(const RslMapOptions& o) {
  if (o.q1_hi_deg <= o.q1_lo_deg || o.q2_hi_deg <= o.q2_lo_deg) {
    std::fprintf(stderr, "aa-bench rsl-map: each range must be LO < HI\n");
    return 2;
  }
  const double cells = (o.q1_hi_deg - o.q1_lo_deg) / o.step_deg * (o.q2_hi_deg - o.q2_lo_deg) / o.step_deg;
  constexpr double kMaxCells = 4e6;  // 64 MB of CSV: more is a typo in --step-deg, not a plot
  if (cells > kMaxCells) {
    std::fprintf(stderr, "aa-bench rsl-map: %.0f grid cells, more than %.0f: use a larger --step-deg\n", cells, kMaxCells);
    return 2;
  }
  const sim::ScenarioConfig config = o.scenario ? sim::load_scenario_file(*o.scenario)
                                                : sim::parse_scenario(sim::default_scenario_toml(), "<built-in default>");
  sim::World world(config);
  while (world.time_s() < o.at_s) world.step();

  std::ofstream file;
  if (o.csv_path != "-") {
    file.open(o.csv_path);
    if (!file) {
      std::fprintf(stderr, "aa-bench rsl-map: cannot write %s\n", o.csv_path.c_str());
      return 1;
    }
  }
  std::ostream& out = o.csv_path == "-" ? std::cout : file;
  out << "q1_deg,q2_deg,rsl_dbm\n";
  const auto n1 = static_cast<long>(std::floor((o.q1_hi_deg - o.q1_lo_deg) / o.step_deg)) + 1;
  const auto n2 = static_cast<long>(std::floor((o.q2_hi_deg - o.q2_lo_deg) / o.step_deg)) + 1;
  char line[96];
  for (long j = 0; j < n2; ++j) {
    const double q2 = o.q2_lo_deg + static_cast<double>(j) * o.step_deg;
    for (long i = 0; i < n1; ++i) {
      const double q1 = o.q1_lo_deg + static_cast<double>(i) * o.step_deg;
      std::snprintf(line, sizeof line, "%.4f,%.4f,%.3f\n", q1, q2, world.rsl_at_joints_dbm(q1, q2));
      out << line;
    }
  }
  out.flush();
  if (!out) {
    std::fprintf(stderr, "aa-bench rsl-map: write error on %s\n", o.csv_path.c_str());
    return 1;
  }
  return 0;
}

}  // namespace aa::bench
