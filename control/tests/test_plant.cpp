#include "control/authority.hpp"
#include "control/flow.hpp"
#include "control/plant.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ema::control {
namespace {

TEST(Plant, CoefficientsFollowFromTable1) {
  const PlantCoefficients c = coefficients(PhysicalParams{});
  // a1 = -9 eta / (2 R^2 rho_r) = -9 * 16e-3 / (2 * 6.25e-8 * 7500) = -0.144 / 9.375e-4 = -153.6 1/s
  EXPECT_NEAR(c.a1, -153.6, 1e-9);
  // a2 = -0.15 rho_f / (R rho_r) = -159 / 1.875 = -84.8 1/m
  EXPECT_NEAR(c.a2, -84.8, 1e-9);
  // a3 = -2.25 rho_f / (R rho_r) = -2385 / 1.875 = -1272 1/m
  EXPECT_NEAR(c.a3, -1272.0, 1e-9);
  // a4 = sqrt(2 R rho_f / eta) = sqrt(0.53 / 0.016) = sqrt(33.125) = 5.75543...
  EXPECT_NEAR(c.a4, std::sqrt(33.125), 1e-12);
  EXPECT_NEAR(c.a4, 5.7554, 1e-4);
  // a5 = M / rho_r = 1.23e6 / 7500 = 164 m/(s^2 T/m)
  EXPECT_NEAR(c.a5, 164.0, 1e-9);
}

TEST(Plant, DragIsOddAndOpposesRelativeMotion) {
  const PlantCoefficients c = coefficients(PhysicalParams{});
  for (double w : {1e-5, 1e-3, 0.01, 0.1}) {
    EXPECT_LT(drag_accel(c, w), 0.0) << w;
    EXPECT_DOUBLE_EQ(drag_accel(c, -w), -drag_accel(c, w)) << w;
  }
  EXPECT_EQ(drag_accel(c, 0.0), 0.0);
}

TEST(Plant, DragSlopeMatchesFiniteDifference) {
  const PlantCoefficients c = coefficients(PhysicalParams{});
  for (double w : {-0.02, -1e-3, 2e-4, 5e-3, 0.05}) {
    const double h = 1e-8;
    const double fd = (drag_accel(c, w + h) - drag_accel(c, w - h)) / (2 * h);
    EXPECT_NEAR(drag_accel_slope(c, w), fd, 1e-5 * std::abs(fd)) << w;
  }
}

TEST(Plant, Rk4MatchesExactSolutionOfLinearDrag) {
  // With a2 = a3 = 0 the plant is v' = a1 (v - vf) + a5 u: v(t) = v_inf + (v0 - v_inf) exp(a1 t),
  // v_inf = vf - a5 u / a1. RK4's local error is O(dt^5); at dt |a1| = 0.015 it is far below 1e-12.
  PlantCoefficients c = coefficients(PhysicalParams{});
  c.a2 = 0.0;
  c.a3 = 0.0;
  const double u = 4e-3, vf = 3e-3, dt = 1e-4;
  AxisState s{0.0, 0.0};
  for (int i = 0; i < 1000; ++i) s = rk4_step(c, s, u, vf, vf, vf, dt);
  const double t = 0.1, v_inf = vf - c.a5 * u / c.a1;
  const double v = v_inf + (0.0 - v_inf) * std::exp(c.a1 * t);
  const double p = v_inf * t + (0.0 - v_inf) * (std::exp(c.a1 * t) - 1.0) / c.a1;
  EXPECT_NEAR(s.velocity_mps, v, 1e-12);
  EXPECT_NEAR(s.position_m, p, 1e-12);
}

TEST(Flow, ProfilesMatchEquations29And30) {
  FlowProfile f{FlowKind::kPulsatile, 0.035};
  // eq. 29 at t = 0.25 s: sin(pi/2) = 1, v = 0.035 * 2.15 = 0.07525 m/s, the peak
  EXPECT_NEAR(f.velocity_mps(0.25), 0.07525, 1e-12);
  EXPECT_NEAR(f.peak_mps(), 0.07525, 1e-12);
  f.kind = FlowKind::kPulsatileHalved;
  EXPECT_NEAR(f.velocity_mps(12.25), 0.5 * 0.07525, 1e-12);  // eq. 30: halved for t >= 12 s
  EXPECT_NEAR(f.velocity_mps(11.25), 0.07525, 1e-12);
}

TEST(Authority, MaxRelativeSpeedAtTheCapIsAboutOneCentimetrePerSecond) {
  const PlantCoefficients c = coefficients(PhysicalParams{});
  const double w = max_relative_speed_mps(c, 1e-2);
  // By definition the drag at w balances a5 * cap = 1.64 m/s^2; linear drag alone would give
  // 1.64 / 153.6 = 1.068 cm/s, the nonlinear terms make it somewhat less (docs/physics.md section 4: about 1.0 cm/s).
  EXPECT_NEAR(-drag_accel(c, w), c.a5 * 1e-2, 1e-9);
  EXPECT_LT(w, 1.64 / 153.6);
  EXPECT_GT(w, 0.009);
}

TEST(Authority, HoldingAgainstPaperFlowNeedsFarMoreThanTheCap) {
  const PlantCoefficients c = coefficients(PhysicalParams{});
  // Holding (y_d' = 0) against flow v_f means w = -v_f: a5 u = -drag(-v_f) = -(a1 w + a2|w|w + a3 ...).
  // At v_f = 0.035: 153.6 * 0.035 + 84.8 * 0.035^2 + 1272 * 0.035^2 / (1 + 5.7554 sqrt(0.035))
  //   = 5.376 + 0.104 + 0.750 = 6.230 m/s^2, u = -6.230 / 164 = -0.0380 T/m (docs/physics.md section 4: about 0.038);
  // at the eq. 29 peak 0.07525 m/s the same sum gives about -0.090 T/m. The gradient pushes upstream.
  EXPECT_NEAR(feedforward_gradient_tpm(c, 0.0, 0.0, 0.035), -0.0380, 0.0005);
  EXPECT_NEAR(feedforward_gradient_tpm(c, 0.0, 0.0, 0.07525), -0.090, 0.002);
}

}  // namespace
}  // namespace ema::control
