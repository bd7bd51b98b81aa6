// The PID baseline under the cap: the cap only ever reduces its request, and the integrator never grows
// in the direction the cap clipped.
#include "control/control_stack.hpp"
#include "control/pid_baseline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace ema::control {
namespace {

ControlStackConfig pid_stack(int axes) {
  ControlStackConfig c;
  c.law = ControlLawKind::kPid;
  c.plant = coefficients(PhysicalParams{});
  c.gains = derive_gains({0.05, 0.05, 0.1, IntegralRule::kImc});
  c.pid = *derive_pid_gains(c.plant, c.gains);
  c.axes = axes;
  c.actuation = ActuationMatrix::Identity(axes, axes) * 1e-3;  // 1 mT/m per A
  c.current_limit_a = CoilVector::Constant(axes, 100.0);       // 0.1 T/m: the cap binds first
  return c;
}

StateEstimate at(double x_m, double y_m = 0.0) {
  StateEstimate e;
  e.position_m = AxisVector(x_m, y_m, 0.0);
  e.valid = true;
  return e;
}

TEST(PidLimits, CapOnlyEverReducesThePidRequestAndKeepsItsDirection) {
  ControlStack stack(pid_stack(2));
  const Reference ref{};
  // 1 mm and 0.5 mm of error: Kp e alone is about 0.047 and 0.023 T/m, far past the 0.01 T/m cap.
  const ControlCycle& c = stack.step(ref, at(-1e-3, -0.5e-3));
  EXPECT_TRUE(c.saturated);
  EXPECT_LE(c.cap.applied_tpm.norm(), 1e-2 * (1.0 + 1e-12));
  EXPECT_LE(c.cap.applied_tpm.norm(), c.law.request_tpm.norm());
  // Same direction: the applied vector is a positive multiple of the request.
  EXPECT_NEAR(c.cap.applied_tpm[0] * c.law.request_tpm[1] - c.cap.applied_tpm[1] * c.law.request_tpm[0], 0.0, 1e-15);
  EXPECT_GT(c.cap.applied_tpm.dot(c.law.request_tpm), 0.0);
}

TEST(PidLimits, RequestWithinTheCapPassesUnchanged) {
  ControlStack stack(pid_stack(1));
  const Reference ref{};
  // 10 um of error: about 4.7e-4 T/m, well inside the cap.
  const ControlCycle& c = stack.step(ref, at(-10e-6));
  EXPECT_FALSE(c.saturated);
  EXPECT_DOUBLE_EQ(c.cap.applied_tpm[0], c.law.request_tpm[0]);
}

TEST(PidLimits, IntegratorDoesNotGrowWhileTheCapClipsThatWay) {
  ControlStack stack(pid_stack(1));
  const Reference ref{};
  for (int k = 0; k < 1000; ++k) stack.step(ref, at(-1e-3));  // e = +1 mm, request positive, clipped
  EXPECT_EQ(stack.pid().integral_m_s()[0], 0.0);
}

TEST(PidLimits, IntegratorUnwindsAgainstTheClippedDirection) {
  PidBaseline pid(*derive_pid_gains(coefficients(PhysicalParams{}), derive_gains({0.05, 0.05, 0.1, IntegralRule::kImc})),
                  1, true);
  CapResult clipped_up;
  clipped_up.saturated = true;
  clipped_up.clipped_direction[0] = 1;
  LawStep s;
  s.error_m[0] = -2e-6;  // error that lowers u: allowed even while clipped upward
  pid.commit(s, clipped_up, 1e-3);
  EXPECT_DOUBLE_EQ(pid.integral_m_s()[0], -2e-9);
  s.error_m[0] = 2e-6;  // error that would raise u further past the cap: refused
  pid.commit(s, clipped_up, 1e-3);
  EXPECT_DOUBLE_EQ(pid.integral_m_s()[0], -2e-9);
}

TEST(PidLimits, WithoutAntiWindupTheIntegratorWindsUp) {
  // The contrast that shows the anti-windup test can fail: the same saturated run, integration unconditional.
  ControlStackConfig cfg = pid_stack(1);
  cfg.anti_windup = false;
  ControlStack stack(cfg);
  const Reference ref{};
  for (int k = 0; k < 1000; ++k) stack.step(ref, at(-1e-3));
  EXPECT_NEAR(stack.pid().integral_m_s()[0], 1000 * 1e-3 * 1e-3, 1e-12);  // 1 mm for 1 s
}

TEST(PidLimits, NonFiniteErrorIsDiscarded) {
  PidBaseline pid(PidGains{1.0, 1.0, 0.0, 0.0, 0.0}, 1, true);
  LawStep s;
  s.error_m[0] = std::numeric_limits<double>::quiet_NaN();
  pid.commit(s, CapResult{}, 1e-3);
  EXPECT_EQ(pid.integral_m_s()[0], 0.0);
}

}  // namespace
}  // namespace ema::control
