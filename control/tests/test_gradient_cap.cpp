#include "control/gradient_cap.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <random>

namespace ema::control {
namespace {

TEST(GradientCap, PassesRequestsWithinTheCapUnchanged) {
  const GradientCap cap(kGradientCapLimitTpm);
  const AxisVector r(3e-3, -4e-3, 0.0);  // |r| = 5e-3 < 1e-2
  const CapResult c = cap.apply(r);
  EXPECT_FALSE(c.saturated);
  EXPECT_EQ(c.applied_tpm, r);
}

TEST(GradientCap, LimitsMagnitudeAndKeepsDirection) {
  const GradientCap cap(kGradientCapLimitTpm);
  const AxisVector r(0.03, -0.04, 0.0);  // |r| = 0.05: scaled by 0.2 to (6e-3, -8e-3)
  const CapResult c = cap.apply(r);
  EXPECT_TRUE(c.saturated);
  EXPECT_NEAR(c.applied_tpm.norm(), 1e-2, 1e-15);
  EXPECT_NEAR(c.applied_tpm[0], 6e-3, 1e-15);
  EXPECT_NEAR(c.applied_tpm[1], -8e-3, 1e-15);
  EXPECT_EQ(c.clipped_direction[0], 1);
  EXPECT_EQ(c.clipped_direction[1], -1);
  EXPECT_EQ(c.clipped_direction[2], 0);
}

TEST(GradientCap, OnlyEverReducesARequest) {
  const GradientCap cap(4e-3);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(-0.1, 0.1);
  for (int i = 0; i < 10000; ++i) {
    const AxisVector r(d(rng), d(rng), d(rng));
    const CapResult c = cap.apply(r);
    EXPECT_LE(c.applied_tpm.norm(), r.norm());
    EXPECT_LE(c.applied_tpm.norm(), 4e-3 * (1 + 1e-15));
    for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(c.applied_tpm[k]), std::abs(r[k]));
  }
}

TEST(GradientCap, NonFiniteRequestGivesZero) {
  const GradientCap cap(kGradientCapLimitTpm);
  const CapResult c = cap.apply(AxisVector(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0));
  EXPECT_TRUE(c.non_finite);
  EXPECT_EQ(c.applied_tpm, AxisVector::Zero());
}

}  // namespace
}  // namespace ema::control
