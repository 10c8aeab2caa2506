// LastCall: a repeated call returns the kept result; any change of an
// argument's bits (even -0.0 for 0.0) calls the function again.
#include "aa/plant/last_call.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace aa::plant {
namespace {

TEST(LastCall, CallsAgainOnlyWhenAnArgumentsBitsChange) {
  LastCall<2, double> kept;
  int calls = 0;
  const auto f = [&](double a, double b) {
    return [&calls, a, b] {
      ++calls;
      return std::atan2(a, b);
    };
  };
  EXPECT_EQ(kept({0.0, -1.0}, f(0.0, -1.0)), std::atan2(0.0, -1.0));
  EXPECT_EQ(kept({0.0, -1.0}, f(0.0, -1.0)), std::atan2(0.0, -1.0));
  EXPECT_EQ(calls, 1);
  // -0.0 == 0.0, yet atan2 tells them apart (-pi, not pi): a new call.
  EXPECT_EQ(kept({-0.0, -1.0}, f(-0.0, -1.0)), std::atan2(-0.0, -1.0));
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(kept({-0.0, std::nextafter(-1.0, 0.0)}, f(-0.0, std::nextafter(-1.0, 0.0))),
            std::atan2(-0.0, std::nextafter(-1.0, 0.0)));
  EXPECT_EQ(calls, 3);
}

}  // namespace
}  // namespace aa::plant
