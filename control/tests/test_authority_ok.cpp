// The stack's authority flag: holding the reference against the estimated flow must fit within the cap
// and within every coil's current limit.
#include "control/control_stack.hpp"

#include <gtest/gtest.h>

namespace ema::control {
namespace {

ControlStackConfig one_axis(double current_limit_a) {
  ControlStackConfig c;
  c.plant = coefficients(PhysicalParams{});  // Table 1: a1 = -153.6, a2 = -84.8, a3 = -1272, a4 = 5.7554, a5 = 164
  c.gains = derive_gains({0.05, 0.05, 0.1, IntegralRule::kImc});
  c.axes = 1;
  c.actuation = ActuationMatrix::Constant(1, 1, 1e-3);  // 1 mT/m per A
  c.current_limit_a = CoilVector::Constant(1, current_limit_a);
  return c;
}

StateEstimate in_flow(double flow_mps) {
  StateEstimate e;
  e.valid = true;
  e.flow_mps[0] = flow_mps;
  return e;
}

// Holding still in a 3 mm/s flow: w = -0.003 m/s, drag = a1 w + a2 |w| w + a3 |w| w / (1 + a4 sqrt|w|)
// = 0.46080 + 0.00076 + 0.00870 = 0.47027 m/s^2, so u = -0.47027 / 164 = -2.868e-3 T/m: within the
// 1e-2 T/m cap, and 2.868 A through a 1 mT/m/A coil.
TEST(AuthorityFlag, HoldingWithinTheCapAndTheCurrentLimitHasAuthority) {
  ControlStack stack(one_axis(5.0));
  EXPECT_TRUE(stack.step(Reference{}, in_flow(0.003)).authority_ok);
}

TEST(AuthorityFlag, HoldingWithinTheCapButBeyondACoilsCurrentLimitHasNone) {
  ControlStack stack(one_axis(2.0));  // 2 A reach 2e-3 T/m, less than the 2.868e-3 T/m needed
  EXPECT_FALSE(stack.step(Reference{}, in_flow(0.003)).authority_ok);
}

TEST(AuthorityFlag, HoldingBeyondTheCapHasNoneWhateverTheCoils) {
  // 3.5 cm/s needs 0.038 T/m (docs/physics.md section 4), beyond the cap; 100 A would reach 0.1 T/m.
  ControlStack stack(one_axis(100.0));
  EXPECT_FALSE(stack.step(Reference{}, in_flow(0.035)).authority_ok);
}

}  // namespace
}  // namespace ema::control
