// Reachable gradient (control/authority.hpp): the largest gradient the cap, i = A+ g and the uniform
// current scaling deliver along a direction. Expected values derived by hand from each matrix below.
#include "control/authority.hpp"
#include "control/gradient_cap.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ema::control {
namespace {

constexpr double kCap = 1e-2;  // [T/m]
constexpr double kRel = 1e-12;

/// The shipped 1-axis pair (config/axes_1d.toml): A = [[2.5e-3, -2.5e-3]] T/m/A.
/// A A^T = 2 (2.5e-3)^2 = 1.25e-5, so A+ = A^T (A A^T)^-1 = [2.5e-3, -2.5e-3]^T / 1.25e-5 = [200, -200]^T A per T/m.
ActuationMatrix opposed_pair() {
  ActuationMatrix a(1, 2);
  a << 2.5e-3, -2.5e-3;
  return a;
}

/// Two decoupled axes of unequal strength: A = diag(2e-3, 1e-3) T/m/A, square, so A+ = A^-1 = diag(500, 1000).
ActuationMatrix decoupled_2x2() {
  ActuationMatrix a(2, 2);
  a << 2e-3, 0.0, 0.0, 1e-3;
  return a;
}

/// Two coils that each push both axes: A = 1e-3 [[1, 1], [1, -1]] T/m/A. det = 1e-6 (-1 - 1) = -2e-6, so
/// A^-1 = (1/det) 1e-3 [[-1, -1], [-1, 1]] = [[500, 500], [500, -500]] A per T/m.
ActuationMatrix coupled_2x2() {
  ActuationMatrix a(2, 2);
  a << 1e-3, 1e-3, 1e-3, -1e-3;
  return a;
}

AxisVector unit(int k, double sign = 1.0) {
  AxisVector e = AxisVector::Zero();
  e[k] = sign;
  return e;
}

TEST(ReachableGradient, CapBindsWhenTheCoilsReachFurther) {
  // Opposed pair, 5 A each: along +e0, p = A+ e0 = [200, -200]; each coil allows 5 / 200 = 0.025 T/m,
  // above the cap, so the cap binds: 0.01 T/m and no coil named.
  const GradientReach g = reachable_gradient(opposed_pair(), CoilVector::Constant(2, 5.0), kCap);
  ASSERT_EQ(g.axes, 1);
  EXPECT_DOUBLE_EQ(g.axis[0].positive.gradient_tpm, kCap);
  EXPECT_DOUBLE_EQ(g.axis[0].negative.gradient_tpm, kCap);
  EXPECT_FALSE(g.axis[0].positive.current_limited());
  EXPECT_DOUBLE_EQ(g.worst.gradient_tpm, kCap);
  EXPECT_EQ(g.worst.binding_coil, -1);
  EXPECT_DOUBLE_EQ(g.any_direction_tpm, kCap);
}

TEST(ReachableGradient, CurrentLimitsBindBelowTheCap) {
  // Opposed pair, 0.1 A each: 0.1 / 200 = 5e-4 T/m, below the 1e-2 cap; both coils tie, the first is named.
  const GradientReach g = reachable_gradient(opposed_pair(), CoilVector::Constant(2, 0.1), kCap);
  EXPECT_NEAR(g.axis[0].positive.gradient_tpm, 5e-4, 5e-4 * kRel);
  EXPECT_NEAR(g.axis[0].negative.gradient_tpm, 5e-4, 5e-4 * kRel);
  EXPECT_EQ(g.axis[0].positive.binding_coil, 0);
  EXPECT_NEAR(g.worst.gradient_tpm, 5e-4, 5e-4 * kRel);
  EXPECT_TRUE(g.worst.current_limited());
  EXPECT_EQ(g.worst_axis, 0);
  EXPECT_NEAR(g.any_direction_tpm, 5e-4, 5e-4 * kRel);  // one axis: the only directions are +-e0
}

TEST(ReachableGradient, TheTightestCoilBinds) {
  // Opposed pair, limits [0.1, 0.05] A: coil 0 allows 0.1 / 200 = 5e-4, coil 1 0.05 / 200 = 2.5e-4 T/m.
  const GradientReach g = reachable_gradient(opposed_pair(), (CoilVector(2) << 0.1, 0.05).finished(), kCap);
  EXPECT_NEAR(g.worst.gradient_tpm, 2.5e-4, 2.5e-4 * kRel);
  EXPECT_EQ(g.worst.binding_coil, 1);
  EXPECT_EQ(g.axis[0].negative.binding_coil, 1);
}

TEST(ReachableGradient, CoilThatCarriesNothingNeverBinds) {
  // A = [[2.5e-3, 0]]: A A^T = 6.25e-6, A+ = [400, 0]^T. Coil 1 carries no current along e0, so its
  // 1 mA limit sets no bound (L / |p| = infinity there); coil 0 allows 1 / 400 = 2.5e-3 T/m.
  ActuationMatrix a(1, 2);
  a << 2.5e-3, 0.0;
  const CoilVector lim = (CoilVector(2) << 1.0, 1e-3).finished();
  ASSERT_FALSE(Allocator::validate(a, lim, 1e3).has_value());
  const GradientReach g = reachable_gradient(a, lim, kCap);
  EXPECT_NEAR(g.worst.gradient_tpm, 2.5e-3, 2.5e-3 * kRel);
  EXPECT_EQ(g.worst.binding_coil, 0);
}

TEST(ReachableGradient, EachAxisAndTheWorst) {
  // A+ = diag(500, 1000), 2 A per coil: axis 0 reaches 2 / 500 = 4e-3 T/m (coil 0), axis 1
  // 2 / 1000 = 2e-3 T/m (coil 1): the worst is axis 1. Rows of A+ have norms 500 and 1000, so over every
  // direction min(2 / 500, 2 / 1000) = 2e-3 too (a diagonal loads both coils but each less).
  const GradientReach g = reachable_gradient(decoupled_2x2(), CoilVector::Constant(2, 2.0), kCap);
  ASSERT_EQ(g.axes, 2);
  EXPECT_NEAR(g.axis[0].positive.gradient_tpm, 4e-3, 4e-3 * kRel);
  EXPECT_EQ(g.axis[0].positive.binding_coil, 0);
  EXPECT_NEAR(g.axis[1].positive.gradient_tpm, 2e-3, 2e-3 * kRel);
  EXPECT_NEAR(g.axis[1].negative.gradient_tpm, 2e-3, 2e-3 * kRel);
  EXPECT_EQ(g.axis[1].negative.binding_coil, 1);
  EXPECT_NEAR(g.worst.gradient_tpm, 2e-3, 2e-3 * kRel);
  EXPECT_EQ(g.worst_axis, 1);
  EXPECT_EQ(g.worst_sign, 1);  // +e1 is found first; -e1 ties
  EXPECT_NEAR(g.any_direction_tpm, 2e-3, 2e-3 * kRel);
  EXPECT_EQ(g.axis[2].positive.gradient_tpm, 0.0);  // beyond the configured axes: untouched
}

TEST(ReachableGradient, ADiagonalCanReachLessThanEveryAxis) {
  // A+ = [[500, 500], [500, -500]], 1 A per coil. Along e0, p = column 0 = [500, 500]: 1 / 500 = 2e-3
  // T/m; along e1, p = [500, -500]: 2e-3 T/m as well. Along d = (e0 + e1) / sqrt 2, p = [1000 / sqrt 2, 0]:
  // coil 0 carries it all, 1 / (1000 / sqrt 2) = sqrt 2 * 1e-3 = 1.414e-3 T/m, and coil 1 none. Rows of A+
  // have norm 500 sqrt 2, so the worst over every direction is 1 / (500 sqrt 2) = sqrt 2 * 1e-3 as well.
  const ActuationMatrix a = coupled_2x2();
  const CoilVector lim = CoilVector::Constant(2, 1.0);
  const GradientReach g = reachable_gradient(a, lim, kCap);
  EXPECT_NEAR(g.worst.gradient_tpm, 2e-3, 2e-3 * kRel);
  const double diag = std::sqrt(2.0) * 1e-3;
  EXPECT_NEAR(g.any_direction_tpm, diag, diag * kRel);
  const Allocator al(a, lim);
  const DirectionReach d = reachable_along(al, kCap, AxisVector(1.0, 1.0, 0.0) / std::sqrt(2.0));
  EXPECT_NEAR(d.gradient_tpm, diag, diag * kRel);
  EXPECT_EQ(d.binding_coil, 0);
}

/// What the loop does to a request: the cap, then the allocation (control/control_stack.hpp).
AllocationResult deliver(const Allocator& al, const AxisVector& request_tpm) {
  return al.allocate(GradientCap(kCap).apply(request_tpm).applied_tpm);
}

/// At s_max(d) the loop delivers s_max d unreduced with some limit exactly met; beyond it, a limit
/// brings the gradient back to s_max d and never past it.
void expect_lands_at_a_limit(const ActuationMatrix& a, const CoilVector& lim, const AxisVector& d) {
  const Allocator al(a, lim);
  const DirectionReach r = reachable_along(al, kCap, d);
  const double s = r.gradient_tpm;
  const AllocationResult at = deliver(al, s * d);
  // Unreduced (up to rounding of s |p_j| against L_j) and in the requested direction.
  EXPECT_GE(at.scale, 1.0 - kRel);
  EXPECT_LE((at.achieved_tpm - s * d).norm(), s * 1e-9);
  double worst_use = 0.0;  // largest |i_j| / L_j
  for (int j = 0; j < lim.size(); ++j) {
    EXPECT_LE(std::abs(at.current_a[j]), lim[j] * (1.0 + kRel)) << "coil " << j;
    worst_use = std::max(worst_use, std::abs(at.current_a[j]) / lim[j]);
  }
  if (r.current_limited()) {
    EXPECT_NEAR(std::abs(at.current_a[r.binding_coil]) / lim[r.binding_coil], 1.0, kRel);
    EXPECT_LT(s, kCap);
  } else {
    EXPECT_DOUBLE_EQ(s, kCap);
    EXPECT_LE(worst_use, 1.0 + kRel);
  }
  // Asking for more: some limit reduces it, back to s_max along d, never beyond.
  for (const double over : {1.0 + 1e-6, 1.5, 10.0}) {
    const AllocationResult more = deliver(al, over * s * d);
    EXPECT_LE(more.achieved_tpm.norm(), s * (1.0 + kRel)) << "over " << over;
    EXPECT_NEAR(more.achieved_tpm.norm(), s, s * 1e-9) << "over " << over;
    EXPECT_LE((more.achieved_tpm - s * d).norm(), s * 1e-9) << "over " << over;
    for (int j = 0; j < lim.size(); ++j) EXPECT_LE(std::abs(more.current_a[j]), lim[j] * (1.0 + kRel));
  }
}

TEST(ReachableGradient, AllocatedItLandsExactlyAtALimit) {
  const ActuationMatrix pair = opposed_pair();
  for (const double l : {5.0, 0.1, 0.02}) {  // cap binds, then the coils bind
    SCOPED_TRACE(l);
    expect_lands_at_a_limit(pair, CoilVector::Constant(2, l), unit(0));
    expect_lands_at_a_limit(pair, CoilVector::Constant(2, l), unit(0, -1.0));
  }
  for (const ActuationMatrix& a : {decoupled_2x2(), coupled_2x2()}) {
    for (const double l : {50.0, 2.0, 0.5}) {
      SCOPED_TRACE(l);
      const CoilVector lim = CoilVector::Constant(2, l);
      for (int k = 0; k < 2; ++k) {
        expect_lands_at_a_limit(a, lim, unit(k));
        expect_lands_at_a_limit(a, lim, unit(k, -1.0));
      }
      expect_lands_at_a_limit(a, lim, AxisVector(1.0, 1.0, 0.0) / std::sqrt(2.0));
    }
  }
}

TEST(ReachableGradient, ThreeAxesRandomDirectionsNeverReachBelowTheAnyDirectionFigure) {
  // The shipped 3-axis layout (config/axes_3d.toml) with limits low enough that the coils bind.
  ActuationMatrix a(3, 8);
  a << 2.5e-3, 0.4e-3, -2.5e-3, -0.4e-3, 1.0e-3, 0.2e-3, -1.0e-3, -0.2e-3,  //
      0.3e-3, 2.5e-3, -0.3e-3, -2.5e-3, 0.2e-3, 1.0e-3, -0.2e-3, -1.0e-3,   //
      0.8e-3, 0.8e-3, 0.8e-3, 0.8e-3, -2.0e-3, -2.0e-3, -2.0e-3, -2.0e-3;
  const CoilVector lim = CoilVector::Constant(8, 0.5);
  ASSERT_FALSE(Allocator::validate(a, lim, 100).has_value());
  const GradientReach g = reachable_gradient(a, lim, kCap);
  EXPECT_TRUE(g.worst.current_limited());
  EXPECT_LE(g.any_direction_tpm, g.worst.gradient_tpm);
  for (int k = 0; k < 3; ++k) {  // opposite directions reach the same (authority.hpp)
    EXPECT_DOUBLE_EQ(g.axis[static_cast<std::size_t>(k)].positive.gradient_tpm,
                     g.axis[static_cast<std::size_t>(k)].negative.gradient_tpm);
    EXPECT_GE(g.axis[static_cast<std::size_t>(k)].positive.gradient_tpm, g.worst.gradient_tpm);
  }
  const Allocator al(a, lim);
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int t = 0; t < 200; ++t) {
    AxisVector d(n(rng), n(rng), n(rng));
    d.normalize();
    const DirectionReach r = reachable_along(al, kCap, d);
    EXPECT_GE(r.gradient_tpm, g.any_direction_tpm * (1.0 - kRel));
    if (t < 20) expect_lands_at_a_limit(a, lim, d);
  }
}

}  // namespace
}  // namespace ema::control
