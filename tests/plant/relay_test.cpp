#include "aa/plant/relay.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace aa::plant {
namespace {

using hal::RelayContact;

// Steps a relay at 10 us and records every change of the contact.
class Bench {
 public:
  struct Change {
    double t_s;
    RelayContact contact;
  };

  explicit Bench(const RelayParams& params = {}) : relay(params) {}

  double t_s() const { return static_cast<double>(steps_) * kDtS; }

  // Steps until t_end_s with this load on the common contact.
  void run_until(double t_end_s, double current_a = 0.0, bool driver_active = false) {
    const auto end = std::llround(t_end_s / kDtS);
    while (steps_ < end) {
      const RelayContact before = relay.contact();
      relay.step(kDtS, current_a, driver_active);
      ++steps_;
      if (relay.contact() != before) changes.push_back({t_s(), relay.contact()});
    }
  }

  static constexpr double kDtS = 1e-5;
  RelayModel relay;
  std::vector<Change> changes;

 private:
  long long steps_ = 0;
};

// The contact changes from 'from' to 'to' expected with the default 3 bounces:
// the first make at t_make_s, then open/closed in 1/6 ms slots, settled at +1 ms.
void expect_make_with_bounces(const std::vector<Bench::Change>& changes, std::size_t first, double t_make_s,
                              RelayContact made) {
  ASSERT_EQ(changes.size(), first + 7);
  const double slot_s = 0.001 / 6.0;
  for (std::size_t i = 0; i < 7; ++i) {
    const Bench::Change& c = changes[first + i];
    EXPECT_NEAR(c.t_s, t_make_s + static_cast<double>(i) * slot_s, 1.5 * Bench::kDtS) << i;
    EXPECT_EQ(c.contact, i % 2 == 0 ? made : RelayContact::open) << i;
  }
}

TEST(RelayModel, RestsOnNcWithCoilOff) {
  Bench b;
  b.run_until(0.05);
  EXPECT_FALSE(b.relay.coil());
  EXPECT_EQ(b.relay.contact(), RelayContact::horizontal);
  EXPECT_EQ(b.relay.transfers(), 0);
  EXPECT_TRUE(b.changes.empty());
}

TEST(RelayModel, OperateOpensAtOnceThenMakesNoAfterOperateTimeWithBounce) {
  Bench b;
  b.relay.set_coil(true);
  b.run_until(0.02);
  ASSERT_FALSE(b.changes.empty());
  EXPECT_NEAR(b.changes[0].t_s, Bench::kDtS, 1e-12);  // NC breaks in the first step
  EXPECT_EQ(b.changes[0].contact, RelayContact::open);
  expect_make_with_bounces(b.changes, 1, 0.007, RelayContact::vertical);
  EXPECT_EQ(b.relay.contact(), RelayContact::vertical);
  EXPECT_EQ(b.relay.transfers(), 1);
}

TEST(RelayModel, ReleaseMakesNcAfterReleaseTimeWithBounce) {
  Bench b;
  b.relay.set_coil(true);
  b.run_until(0.02);
  b.changes.clear();
  b.relay.set_coil(false);
  b.run_until(0.04);
  ASSERT_FALSE(b.changes.empty());
  EXPECT_EQ(b.changes[0].contact, RelayContact::open);
  expect_make_with_bounces(b.changes, 1, 0.023, RelayContact::horizontal);
  EXPECT_EQ(b.relay.transfers(), 2);
}

TEST(RelayModel, CoilToggledMidTransitTurnsBackFromWhereItIs) {
  Bench b;
  b.relay.set_coil(true);
  b.run_until(0.003);  // 3/7 of the way to NO
  b.relay.set_coil(false);
  b.run_until(0.02);
  for (const Bench::Change& c : b.changes) EXPECT_NE(c.contact, RelayContact::vertical);
  // Back over 3/7 of the release stroke: NC makes at 3 ms + 3/7 * 3 ms.
  expect_make_with_bounces(b.changes, 1, 0.003 + 3.0 / 7.0 * 0.003, RelayContact::horizontal);
  EXPECT_EQ(b.relay.transfers(), 1);  // it left NC once
}

TEST(RelayModel, CoilToggledDuringBounceLeavesFromTheGap) {
  Bench b;
  b.relay.set_coil(true);
  b.run_until(0.00725);  // first bounce gap (7.167 .. 7.333 ms)
  ASSERT_EQ(b.relay.contact(), RelayContact::open);
  b.relay.set_coil(false);
  b.run_until(0.02);
  EXPECT_EQ(b.relay.transfers(), 2);
  // A full release stroke from NO: NC makes at 7.25 + 3 ms.
  const std::size_t first_nc = b.changes.size() - 7;
  expect_make_with_bounces(b.changes, first_nc, 0.01025, RelayContact::horizontal);
}

TEST(RelayModel, NoBounceWhenBounceCountIsZero) {
  RelayParams p;
  p.bounce_count = 0;
  Bench b(p);
  b.relay.set_coil(true);
  b.run_until(0.02);
  ASSERT_EQ(b.changes.size(), 2u);
  EXPECT_NEAR(b.changes[1].t_s, 0.007, 1.5 * Bench::kDtS);
  EXPECT_EQ(b.changes[1].contact, RelayContact::vertical);
}

TEST(RelayModel, HotWhenCurrentFlowsAtBreakCountedOnce) {
  Bench b;
  b.relay.set_coil(true);
  b.run_until(0.02, 0.5, false);  // 0.5 A still flowing as NC breaks, and through the bounces
  EXPECT_EQ(b.relay.hot_switches(), 1);
  EXPECT_EQ(b.relay.transfers(), 1);
}

TEST(RelayModel, HotWhenCurrentFlowsOnlyAsTheContactBreaks) {
  Bench b;
  b.relay.set_coil(true);
  b.run_until(Bench::kDtS, 0.2, false);  // the break step
  b.run_until(0.02, 0.0, false);
  EXPECT_EQ(b.relay.hot_switches(), 1);
}

TEST(RelayModel, CurrentOnlyInMidTransitIsNotHot) {
  Bench b;
  b.relay.set_coil(true);
  b.run_until(0.001, 0.0, false);
  b.run_until(0.006, 0.2, true);  // nothing breaks or makes in this window
  b.run_until(0.02, 0.0, false);
  EXPECT_EQ(b.relay.hot_switches(), 0);
}

TEST(RelayModel, ColdWhenNoCurrentAndDriverCoasting) {
  Bench b;
  b.relay.set_coil(true);
  b.run_until(0.02, 0.005, false);  // 5 mA: below the 10 mA threshold
  b.relay.set_coil(false);
  b.run_until(0.04, 0.0, false);
  EXPECT_EQ(b.relay.transfers(), 2);
  EXPECT_EQ(b.relay.hot_switches(), 0);
}

TEST(RelayModel, HotWhenDriverActiveEvenWithoutCurrent) {
  Bench b;
  b.relay.set_coil(true);
  b.run_until(0.02, 0.0, true);
  EXPECT_EQ(b.relay.hot_switches(), 1);
}

TEST(RelayModel, HotWhenDriverStartsDuringBounce) {
  Bench b;
  b.relay.set_coil(true);
  b.run_until(0.00705);  // cold break, cold first make
  EXPECT_EQ(b.relay.hot_switches(), 0);
  b.run_until(0.0075, 0.0, true);  // the driver comes on while the contact still chatters
  EXPECT_EQ(b.relay.hot_switches(), 1);
}

TEST(RelayModel, DrivingAfterContactSettledIsNotASwitch) {
  Bench b;
  b.relay.set_coil(true);
  b.run_until(0.0081);  // settled at 8 ms
  b.run_until(0.05, 1.0, true);
  EXPECT_EQ(b.relay.hot_switches(), 0);
}

TEST(RelayModel, AWeldHoldsTheRequestAndTheTransferFollowsOnceItReleases) {
  Bench b;
  b.relay.set_fault(RelayModel::ContactFault::welded);
  b.relay.set_coil(true);
  b.run_until(0.05);
  EXPECT_EQ(b.relay.contact(), RelayContact::horizontal);  // held on NC
  EXPECT_EQ(b.relay.transfers(), 0);
  EXPECT_EQ(b.relay.transfers_refused_by_weld(), 1);  // once per request, not per step
  b.relay.set_fault(RelayModel::ContactFault::none);
  b.run_until(0.1);
  EXPECT_EQ(b.relay.contact(), RelayContact::vertical);
  EXPECT_EQ(b.relay.transfers(), 1);
  EXPECT_EQ(b.relay.transfers_after_weld(), 1);
  // The coil's requests reconcile: one change, one transfer made late.
  EXPECT_EQ(b.relay.transfers() + b.relay.transfers_refused_by_weld() - b.relay.transfers_after_weld(), 1);
}

TEST(RelayModel, ARequestWithdrawnUnderAWeldCostsNoTransfer) {
  Bench b;
  b.relay.set_fault(RelayModel::ContactFault::welded);
  b.relay.set_coil(true);
  b.run_until(0.05);
  b.relay.set_coil(false);  // the firmware rests its coil after the welded fault
  b.run_until(0.1);
  b.relay.set_fault(RelayModel::ContactFault::none);
  b.run_until(0.15);
  EXPECT_EQ(b.relay.contact(), RelayContact::horizontal);
  EXPECT_EQ(b.relay.transfers(), 0);
  EXPECT_EQ(b.relay.transfers_refused_by_weld(), 1);
  EXPECT_EQ(b.relay.transfers_after_weld(), 0);
  // Two coil changes, one held request, no transfer: transfers + held -
  // late counts 1 where the firmware counts 2 switches (soak seeds 4, 6,
  // 10, 14 were off by such cases). The coil changes count them exactly.
  EXPECT_EQ(b.relay.coil_changes(), 2);
}

// contact() is kept from the last change (the world reads it several times a
// step): an open-contact fault reads open at once, before any step, and its
// end reads the resting contact again; a coil change alone moves nothing
// until the next step.
TEST(RelayModel, ContactReadsAFaultAtOnceAndACoilChangeAtTheNextStep) {
  Bench b;
  b.relay.set_fault(RelayModel::ContactFault::open);
  EXPECT_EQ(b.relay.contact(), RelayContact::open);
  b.relay.set_fault(RelayModel::ContactFault::none);
  EXPECT_EQ(b.relay.contact(), RelayContact::horizontal);
  b.relay.set_coil(true);
  EXPECT_EQ(b.relay.contact(), RelayContact::horizontal);
  b.run_until(Bench::kDtS);
  EXPECT_EQ(b.relay.contact(), RelayContact::open);  // in transit
  b.run_until(0.05);
  EXPECT_EQ(b.relay.contact(), RelayContact::vertical);
  b.relay.set_fault(RelayModel::ContactFault::open);
  EXPECT_EQ(b.relay.contact(), RelayContact::open);
  b.relay.set_fault(RelayModel::ContactFault::none);
  EXPECT_EQ(b.relay.contact(), RelayContact::vertical);
}

TEST(RelayModel, RejectsBadParameters) {
  RelayParams p;
  p.operate_s = -0.001;
  EXPECT_THROW(RelayModel{p}, std::invalid_argument);
  RelayModel r;
  EXPECT_THROW(r.step(0.0, 0.0, false), std::invalid_argument);
}

}  // namespace
}  // namespace aa::plant
