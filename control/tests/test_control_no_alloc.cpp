// The control step allocates nothing: a counting global operator new catches the C++ heap, and Eigen's
// EIGEN_RUNTIME_NO_MALLOC check (set_is_malloc_allowed(false)) catches Eigen's own malloc path.
#include "control/control_stack.hpp"
#include "control/model_observer.hpp"
#include "control/reference_shaper.hpp"
#include "tests/support/counting_new.hpp"

#include <gtest/gtest.h>

namespace ema::control {
namespace {

ControlStackConfig three_axes_eight_coils() {
  ControlStackConfig c;
  c.plant = coefficients(PhysicalParams{});
  c.gains = derive_gains({0.05, 0.05, 0.1, IntegralRule::kImc});
  c.axes = 3;
  c.actuation = ActuationMatrix(3, 8);
  c.actuation << 2.5e-3, 0.4e-3, -2.5e-3, -0.4e-3, 1e-3, 0.2e-3, -1e-3, -0.2e-3,  //
      0.3e-3, 2.5e-3, -0.3e-3, -2.5e-3, 0.2e-3, 1e-3, -0.2e-3, -1e-3,            //
      0.8e-3, 0.8e-3, 0.8e-3, 0.8e-3, -2e-3, -2e-3, -2e-3, -2e-3;
  c.current_limit_a = CoilVector::Constant(8, 0.8);  // low enough that some cycles scale down
  return c;
}

TEST(ControlNoAlloc, ControlStepShaperAndObserverAllocateNothing) {
  ControlStack stack(three_axes_eight_coils());
  ReferenceShaper shaper({2e-3, 2e-2}, 3, 1e-3);
  ModelObserverConfig oc;
  oc.plant = coefficients(PhysicalParams{});
  oc.axes = 3;
  ModelObserver obs(oc);
  PositionMeasurement m;
  obs.reset(m);
  shaper.reset(AxisVector::Zero());

  const long before = ema::testing::allocations();
  Eigen::internal::set_is_malloc_allowed(false);
  AxisVector u = AxisVector::Zero();
  double checksum = 0.0;
  for (int k = 1; k <= 5000; ++k) {
    const std::int64_t t = k * 1'000'000LL;
    obs.propagate(t, u);
    if (k % 10 == 0) {
      m.timestamp_ns = t;
      m.position_m = AxisVector(1e-4 * std::sin(k * 1e-3), 2e-4, -1e-4);
      obs.add_measurement(m);
    }
    const Reference& ref = shaper.step_rate(AxisVector(std::sin(k * 1e-3), 0.5, -0.5), true);
    const ControlCycle& c = stack.step(ref, obs.estimate());
    u = c.applied_tpm;
    checksum += c.alloc.current_a.sum();
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(ema::testing::allocations() - before, 0);
  EXPECT_TRUE(std::isfinite(checksum));
}

TEST(ControlNoAlloc, CounterSeesAnAllocation) {
  // The counting operator new is live in this binary: one new must be seen (the test can fail).
  const long before = ema::testing::allocations();
  auto* p = new int(3);
  EXPECT_EQ(ema::testing::allocations() - before, 1);
  delete p;
}

}  // namespace
}  // namespace ema::control
