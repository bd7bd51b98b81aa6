#include "control/glc.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace ema::control {
namespace {

struct Fixture {
  PlantCoefficients plant = coefficients(PhysicalParams{});
  GlcGains gains = derive_gains({0.05, 0.05, 0.1, IntegralRule::kImc});
};

TEST(Glc, RequestMakesTheLinearisedDynamicsExactAtTheInstant) {
  // Substituting u into the plant must give tau2 y'' + tau1 y' + y = v (eq. 17), for any state.
  Fixture f;
  const GlcController glc(f.plant, f.gains, 1, true);
  Reference ref;
  ref.position_m[0] = 1e-3;
  ref.velocity_mps[0] = -5e-4;
  ref.accel_mps2[0] = 2e-3;
  StateEstimate est;
  est.position_m[0] = 0.7e-3;
  est.velocity_mps[0] = 2.1e-3;
  est.flow_mps[0] = 3e-3;
  const LawStep s = glc.compute(ref, est);
  const double ydd = plant_accel(f.plant, est.velocity_mps[0], est.flow_mps[0], s.request_tpm[0]);
  const double lhs = f.gains.tau2_s2 * ydd + f.gains.tau1_s * est.velocity_mps[0] + est.position_m[0];
  EXPECT_NEAR(lhs, s.outer_v_m[0], 1e-15);
  EXPECT_DOUBLE_EQ(s.error_m[0], 0.3e-3);
}

TEST(Glc, IntegratorRefusesToGrowInTheClippedDirection) {
  Fixture f;
  GlcController glc(f.plant, f.gains, 2, true);
  LawStep s;
  s.error_m = AxisVector(1e-3, -1e-3, 0);
  CapResult cap;
  cap.saturated = true;
  cap.clipped_direction << 1, 1, 0;  // both axes clipped while positive
  glc.commit(s, cap, 1e-3);
  EXPECT_EQ(glc.integral_m_s()[0], 0.0);      // positive error would push u further up: refused
  EXPECT_DOUBLE_EQ(glc.integral_m_s()[1], -1e-6);  // negative error unwinds: allowed
}

TEST(Glc, WithoutAntiWindupTheIntegratorGrowsRegardless) {
  Fixture f;
  GlcController glc(f.plant, f.gains, 1, false);
  LawStep s;
  s.error_m[0] = 1e-3;
  CapResult cap;
  cap.clipped_direction[0] = 1;
  glc.commit(s, cap, 1e-3);
  EXPECT_DOUBLE_EQ(glc.integral_m_s()[0], 1e-6);
}

TEST(Glc, NonFiniteErrorIsDiscarded) {
  Fixture f;
  GlcController glc(f.plant, f.gains, 1, true);
  LawStep s;
  s.error_m[0] = std::numeric_limits<double>::quiet_NaN();
  glc.commit(s, CapResult{}, 1e-3);
  EXPECT_EQ(glc.integral_m_s()[0], 0.0);
}

}  // namespace
}  // namespace ema::control
