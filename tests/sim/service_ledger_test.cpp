// The soak's judge of the service (issue 11): what it blames on the
// controller, what on a cause, and how it times the return to service.
#include "aa/sil/service_ledger.hpp"

#include <gtest/gtest.h>

namespace aa::sil {
namespace {

constexpr double kStepS = 0.1;
constexpr double kThresholdDbm = -85.0;

// A sample with the link up on its peak and the supervisor in monitor.
ServiceSample sample_at(double t_s) {
  ServiceSample s;
  s.t_s = t_s;
  s.step_s = kStepS;
  s.threshold_dbm = kThresholdDbm;
  s.rsl_dbm = -40.0;
  s.hold_rsl_dbm = -40.0;
  s.supervisor_idle = true;
  return s;
}

TEST(ServiceLedger, MotionThatTakesAnUpLinkDownIsTheControllers) {
  ServiceLedger ledger;
  for (int i = 0; i < 100; ++i) {
    ServiceSample s = sample_at(i * kStepS);
    s.supervisor_idle = false;  // searching
    s.rsl_dbm = -100.0;         // down where it went
    s.pointing_loss_db = 60.0;
    s.hold_rsl_dbm = -80.0;     // up, had it stayed
    ledger.observe(s);
  }
  EXPECT_NEAR(ledger.controller_outage_s(), 10.0, 1e-9);
  EXPECT_NEAR(ledger.self_inflicted_s(), 10.0, 1e-9);
}

TEST(ServiceLedger, ASearchForABeamAlreadyLostIsNotBlamed) {
  ServiceLedger ledger;
  for (int i = 0; i < 100; ++i) {
    ServiceSample s = sample_at(i * kStepS);
    s.supervisor_idle = false;
    s.rsl_dbm = -100.0;
    s.pointing_loss_db = 60.0;
    s.hold_rsl_dbm = -95.0;  // down where the slip left it too
    ledger.observe(s);
  }
  EXPECT_EQ(ledger.controller_outage_s(), 0.0);
}

TEST(ServiceLedger, AtTheThresholdsEdgeNothingIsBlamed) {
  // The alternative only 0.5 dB above the threshold: errored either way.
  ServiceLedger ledger;
  ServiceSample s = sample_at(0.0);
  s.supervisor_idle = false;
  s.rsl_dbm = -85.2;
  s.hold_rsl_dbm = -84.5;
  ledger.observe(s);
  EXPECT_EQ(ledger.controller_outage_s(), 0.0);
}

TEST(ServiceLedger, SittingIdleWithTheLinkDownForPointingIsBlamedOnlyWithNoCauseLeft) {
  ServiceLedger ledger;
  ledger.add_cause("fault/stall", 0.0, 5.0);
  for (int i = 0; i < 100; ++i) {
    ServiceSample s = sample_at(i * kStepS);
    s.rsl_dbm = -90.0;
    s.pointing_loss_db = 20.0;  // on the peak: -70 dBm, up
    s.hold_rsl_dbm = -90.0;
    s.in_fault = i < 80;
    s.awaiting_look = i >= 50 && i < 80;  // latched: the part works again from 5 s, the operator clears at 8 s
    ledger.observe(s);
  }
  // 0-5 s the part is broken, 5-8 s the latch waits for the look: causes
  // both. 8-10 s idle in monitor with the link down for pointing: 2 s.
  EXPECT_NEAR(ledger.controller_outage_s(), 2.0, 1e-9);
  EXPECT_NEAR(ledger.awaiting_look_s(), 3.0, 1e-9);
}

TEST(ServiceLedger, TimesTheFaultAndTheServiceFromTheLastCausesEnd) {
  ServiceLedger ledger;
  ledger.add_cause("fault/relay", 1.0, 3.0);
  ledger.add_cause("power_loss", 2.0, 6.0);  // the supply came back later
  for (int i = 0; i < 200; ++i) {
    const double t_s = i * kStepS;
    ServiceSample s = sample_at(t_s);
    s.in_fault = t_s < 7.0;
    s.pointing_loss_db = t_s < 12.0 ? 5.0 : 0.1;  // realigned at 12 s
    ledger.observe(s);
  }
  ASSERT_EQ(ledger.causes().size(), 2u);
  for (const CauseRecord& r : ledger.causes()) {
    EXPECT_NEAR(r.clear_s, 6.0, 1e-9) << r.label;  // no cause left before the supply's return
    EXPECT_NEAR(r.out_of_fault_s, 7.0, 1e-9) << r.label;
    EXPECT_NEAR(r.service_s, 12.0, 1e-9) << r.label;
  }
  EXPECT_NEAR(ledger.worst_fault_outlast_s(20.0), 1.0, 1e-9);
}

TEST(ServiceLedger, AFaultStillActiveAtTheEndCountsUpToTheEnd) {
  ServiceLedger ledger;
  ledger.add_cause("fault/encoder", 0.0, 1.0);
  for (int i = 0; i < 100; ++i) {
    ServiceSample s = sample_at(i * kStepS);
    s.in_fault = true;
    ledger.observe(s);
  }
  EXPECT_NEAR(ledger.worst_fault_outlast_s(10.0), 9.0, 1e-9);
  EXPECT_LT(ledger.causes()[0].service_s, 0.0);
  EXPECT_TRUE(ledger.cause_at(0.5));
  EXPECT_FALSE(ledger.cause_at(1.5));
}

}  // namespace
}  // namespace aa::sil
