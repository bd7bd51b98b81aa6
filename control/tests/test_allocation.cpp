#include "control/allocation.hpp"

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ema::control {
namespace {

ActuationMatrix two_axis_four_coils() {
  ActuationMatrix a(2, 4);
  a << 2.5e-3, 0.4e-3, -2.5e-3, -0.4e-3, 0.3e-3, 2.5e-3, -0.3e-3, -2.5e-3;
  return a;
}

TEST(Allocation, ReproducesTheRequestedGradientWithinLimits) {
  const ActuationMatrix a = two_axis_four_coils();
  const CoilVector lim = CoilVector::Constant(4, 5.0);
  ASSERT_FALSE(Allocator::validate(a, lim, 100).has_value());
  const Allocator al(a, lim);
  const AllocationResult r = al.allocate(AxisVector(4e-3, -3e-3, 0));
  EXPECT_FALSE(r.limited);
  EXPECT_NEAR(r.achieved_tpm[0], 4e-3, 1e-15);  // A A+ = I for full row rank
  EXPECT_NEAR(r.achieved_tpm[1], -3e-3, 1e-15);
}

TEST(Allocation, IsTheMinimumNormSolution) {
  // Any other solution i + n with A n = 0 has a larger norm: check against the null space directions.
  const ActuationMatrix a = two_axis_four_coils();
  const Allocator al(a, CoilVector::Constant(4, 5.0));
  const AllocationResult r = al.allocate(AxisVector(4e-3, 1e-3, 0));
  const Eigen::MatrixXd dense = a;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(dense);
  const Eigen::MatrixXd null = lu.kernel();
  for (int j = 0; j < null.cols(); ++j) {
    const Eigen::VectorXd i = r.current_a;
    EXPECT_NEAR(i.dot(null.col(j)), 0.0, 1e-12);  // orthogonal to the null space
  }
}

TEST(Allocation, OverLimitScalesUniformlyAndKeepsDirection) {
  const ActuationMatrix a = two_axis_four_coils();
  const Allocator al(a, CoilVector::Constant(4, 0.5));
  const AxisVector g(8e-3, 6e-3, 0);
  const AllocationResult r = al.allocate(g);
  EXPECT_TRUE(r.limited);
  EXPECT_LT(r.scale, 1.0);
  EXPECT_LE(r.current_a.cwiseAbs().maxCoeff(), 0.5 + 1e-12);
  // Direction kept: achieved = scale * g.
  EXPECT_NEAR(r.achieved_tpm[0], r.scale * g[0], 1e-15);
  EXPECT_NEAR(r.achieved_tpm[1], r.scale * g[1], 1e-15);
}

TEST(Allocation, CurrentLimitOnlyEverReduces) {
  const ActuationMatrix a = two_axis_four_coils();
  CoilVector lim(4);
  lim << 0.3, 1.0, 2.0, 5.0;
  const Allocator al(a, lim);
  const Allocator unlimited(a, CoilVector::Constant(4, 1e9));
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> d(-0.02, 0.02);
  for (int n = 0; n < 5000; ++n) {
    const AxisVector g(d(rng), d(rng), 0);
    const AllocationResult r = al.allocate(g);
    const AllocationResult free = unlimited.allocate(g);
    ASSERT_LE(r.scale, 1.0);
    for (int i = 0; i < 4; ++i) {
      ASSERT_LE(std::abs(r.current_a[i]), std::abs(free.current_a[i]) + 1e-18);
      ASSERT_LE(std::abs(r.current_a[i]), lim[i] * (1 + 1e-12));
    }
    ASSERT_LE(r.achieved_tpm.norm(), g.norm() * (1 + 1e-12));
  }
}

TEST(Allocation, RankDeficientMatrixIsRefusedWithItsSingularValues) {
  ActuationMatrix a(2, 2);
  a << 1e-3, 2e-3, 2e-3, 4e-3;  // second row = 2 x first
  const auto err = Allocator::validate(a, CoilVector::Constant(2, 5.0), 100);
  ASSERT_TRUE(err.has_value());
  EXPECT_NE(err->find("rank"), std::string::npos);
}

TEST(Allocation, IllConditionedMatrixIsRefused) {
  ActuationMatrix a(2, 2);
  a << 1e-3, 0, 0, 1e-6;  // condition number 1000
  const auto err = Allocator::validate(a, CoilVector::Constant(2, 5.0), 100);
  ASSERT_TRUE(err.has_value());
  EXPECT_NE(err->find("1000"), std::string::npos);
}

}  // namespace
}  // namespace ema::control
