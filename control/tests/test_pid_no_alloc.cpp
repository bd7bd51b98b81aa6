// The PID path of the control stack allocates nothing: a counting operator new and Eigen's
// EIGEN_RUNTIME_NO_MALLOC check, over a run that saturates and unsaturates.
#include "control/control_stack.hpp"
#include "control/reference_shaper.hpp"
#include "tests/support/counting_new.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ema::control {
namespace {

TEST(PidNoAlloc, PidControlStepAllocatesNothing) {
  ControlStackConfig c;
  c.law = ControlLawKind::kPid;
  c.plant = coefficients(PhysicalParams{});
  c.gains = derive_gains({0.05, 0.05, 0.1, IntegralRule::kImc});
  c.pid = *derive_pid_gains(c.plant, c.gains);
  c.axes = 3;
  c.actuation = ActuationMatrix(3, 4);
  c.actuation << 2.5e-3, -2.5e-3, 0.4e-3, -0.4e-3,  //
      0.3e-3, -0.3e-3, 2.5e-3, -2.5e-3,            //
      0.8e-3, 0.8e-3, -2e-3, -2e-3;
  c.current_limit_a = CoilVector::Constant(4, 2.0);
  ControlStack stack(c);
  ReferenceShaper shaper({2e-3, 2e-2}, 3, 1e-3);
  shaper.reset(AxisVector::Zero());
  StateEstimate est;
  est.valid = true;

  const long before = testing::allocations();
  Eigen::internal::set_is_malloc_allowed(false);
  int saturated = 0;
  for (int k = 1; k <= 5000; ++k) {
    const Reference& ref = shaper.step_rate(AxisVector(std::sin(k * 1e-3), 0.5, -0.5), true);
    // A lagging estimate: the error grows to millimetres, so some cycles sit at the cap.
    est.position_m = 0.5 * ref.position_m;
    est.velocity_mps = 0.5 * ref.velocity_mps;
    saturated += stack.step(ref, est).saturated ? 1 : 0;
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(testing::allocations() - before, 0);
  EXPECT_GT(saturated, 0);  // the saturated branch ran too
}

TEST(PidNoAlloc, CounterSeesAnAllocation) {
  const long before = testing::allocations();
  auto* p = new int(3);
  EXPECT_EQ(testing::allocations() - before, 1);
  delete p;
}

}  // namespace
}  // namespace ema::control
