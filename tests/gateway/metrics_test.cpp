// The Prometheus page: RFC 8561 names, units in HELP, values from the
// telemetry (promtool checks the format in gateway.promtool_check_metrics).
#include "aa/gw/metrics.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace aa::gw {
namespace {

bool has_line(const std::string& text, const std::string& line) {
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) {
    if (l == line) return true;
  }
  return false;
}

TEST(Metrics, ValuesFromTheTelemetry) {
  MountView mount;
  const auto now = SteadyClock::now();
  aamsg::align_status_t align{};
  align.mode = aamsg::align_status_t::MODE_PEAK;
  align.rsl_cdbm = -4'150;
  align.rsl_expected_cdbm = -3'350;
  align.alarm_margin_cdb = 600;
  align.alarm = 1;
  align.rsl_below_range = 1;
  mount.align.set(align, now);
  aamsg::servo_status_t servo{};
  servo.position_mdeg[0] = 10'004;
  servo.position_mdeg[1] = -2'500;
  servo.relay_axis = 1;
  servo.relay_switches = 7;
  servo.param_store = aamsg::servo_status_t::PARAMS_CORRUPT;
  mount.servo.set(servo, now);
  aamsg::fault_status_t fault{};
  fault.raised[0] = 2;
  fault.active_mask = 1 << 3;
  mount.fault.set(fault, now);
  aamsg::link_quality_t link{};
  link.utime = 1'000'000;
  link.rsl_dbm = -33.25;
  link.es = 3;
  link.uas = 12;
  mount.link.set(link, now);
  mount.g826.on_sample(link, 1'766'102'400);
  mount.realignments[static_cast<std::size_t>(RealignOutcome::realigned)] = 4;
  mount.commands_dropped = 1;

  const std::string text = render_metrics(mount, GatewayStats{3}, now, 1'766'102'401);
  for (const char* line : {
           "aa_actual_received_level_dbm{source=\"firmware\"} -41.5",
           "aa_actual_received_level_dbm{source=\"simulator_truth\"} -33.25",
           "aa_reference_received_level_dbm -33.5",
           "aa_received_level_alarm_threshold_dbm -39.5",
           "aa_received_level_alarm 1",
           "aa_received_level_below_range 1",
           "aa_alignment_mode{mode=\"peak\"} 1",
           "aa_alignment_mode{mode=\"monitor\"} 0",
           "aa_joint_angle_degrees{joint=\"q1\"} 10.004",
           "aa_joint_angle_degrees{joint=\"q2\"} -2.5",
           "aa_relay_driver_axis{joint=\"q2\"} 1",
           "aa_relay_operations_total 7",
           "aa_param_store{state=\"corrupt\"} 1",
           "aa_param_store{state=\"loaded\"} 0",
           "aa_faults_total{kind=\"stall\"} 2",
           "aa_fault_active{kind=\"relay\"} 1",
           "aa_error_performance_es_seconds_total 3",
           "aa_error_performance_uas_seconds_total 12",
           "aa_error_performance_interval_uas_seconds{interval=\"15min\",bin=\"current\"} 12",
           "aa_error_performance_interval_es_seconds{interval=\"24h\",bin=\"current\"} 3",
           "aa_error_performance_interval_start_timestamp_seconds{interval=\"15min\"} 1766102400",
           "aa_realignments_total{outcome=\"realigned\"} 4",
           "aa_commands_dropped_total 1",
           "aa_rotctld_clients 3",
       }) {
    EXPECT_TRUE(has_line(text, line)) << line << "\n" << text;
  }
}

TEST(Metrics, EveryFamilyHasHelpStartingWithItsUnitAndAType) {
  MountView mount;
  mount.servo.set(aamsg::servo_status_t{}, SteadyClock::now());
  mount.align.set(aamsg::align_status_t{}, SteadyClock::now());
  mount.fault.set(aamsg::fault_status_t{}, SteadyClock::now());
  const std::string text = render_metrics(mount, GatewayStats{}, SteadyClock::now(), 1'766'102'400);
  std::istringstream in(text);
  int families = 0;
  std::string help_name;
  for (std::string l; std::getline(in, l);) {
    if (l.rfind("# HELP ", 0) == 0) {
      ++families;
      help_name = l.substr(7, l.find(' ', 7) - 7);
      const std::string rest = l.substr(7 + help_name.size() + 1);
      EXPECT_TRUE(rest.size() > 3 && rest[0] == '[' && rest.find("] ") != std::string::npos) << l;
    } else if (l.rfind("# TYPE ", 0) == 0) {
      EXPECT_EQ(l.substr(7, help_name.size() + 1), help_name + " ") << "TYPE must follow its HELP: " << l;
    }
  }
  EXPECT_GE(families, 25);
}

TEST(Metrics, RealignmentOutcomesFromTheAlignEvents) {
  using A = aamsg::align_status_t;
  EXPECT_EQ(realign_outcome(A::MODE_PEAK, A::MODE_MONITOR), RealignOutcome::realigned);
  EXPECT_EQ(realign_outcome(A::MODE_VERIFY, A::MODE_MONITOR), RealignOutcome::not_needed);
  EXPECT_EQ(realign_outcome(A::MODE_ACQUIRE, A::MODE_PARKED), RealignOutcome::parked);
  EXPECT_EQ(realign_outcome(A::MODE_ACQUIRE, A::MODE_MANUAL), RealignOutcome::aborted);
  EXPECT_EQ(realign_outcome(A::MODE_PEAK, A::MODE_FAULT), RealignOutcome::fault);
  EXPECT_FALSE(realign_outcome(A::MODE_ACQUIRE, A::MODE_PEAK));
  EXPECT_FALSE(realign_outcome(A::MODE_MONITOR, A::MODE_VERIFY));
  EXPECT_FALSE(realign_outcome(A::MODE_PARKED, A::MODE_MONITOR));
}

}  // namespace
}  // namespace aa::gw
