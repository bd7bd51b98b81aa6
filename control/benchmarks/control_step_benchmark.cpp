// One control step (shaper, GLC, cap, allocation, anti-windup) for 1 and 3 axes, and the same with the
// EKF estimator in front (3 axes, 8 coils). Reports ns per step and the heap allocations counted during
// the timed loop (must be 0).
#include "control/control_stack.hpp"
#include "control/estimation/ekf_state_estimator.hpp"
#include "control/reference_shaper.hpp"
#include "tests/support/counting_new.hpp"

#include <benchmark/benchmark.h>

#include <cmath>

namespace ema::control {
namespace {

ControlStackConfig stack_config(int axes) {
  ControlStackConfig c;
  c.plant = coefficients(PhysicalParams{});
  c.gains = derive_gains({0.05, 0.05, 0.1, IntegralRule::kImc});
  c.axes = axes;
  if (axes == 1) {
    c.actuation.resize(1, 2);
    c.actuation << 2.5e-3, -2.5e-3;
  } else {
    c.actuation.resize(3, 8);
    c.actuation << 2.5e-3, 0.4e-3, -2.5e-3, -0.4e-3, 1e-3, 0.2e-3, -1e-3, -0.2e-3,  //
        0.3e-3, 2.5e-3, -0.3e-3, -2.5e-3, 0.2e-3, 1e-3, -0.2e-3, -1e-3,            //
        0.8e-3, 0.8e-3, 0.8e-3, 0.8e-3, -2e-3, -2e-3, -2e-3, -2e-3;
  }
  c.current_limit_a = CoilVector::Constant(c.actuation.cols(), 5.0);
  return c;
}

void BM_ControlStep(benchmark::State& state) {
  const int axes = static_cast<int>(state.range(0));
  ControlStack stack(stack_config(axes));
  ReferenceShaper shaper({2e-3, 2e-2}, axes, 1e-3);
  shaper.reset(AxisVector::Zero());
  StateEstimate est;
  est.valid = true;
  long k = 0;
  const long before = ema::testing::allocations();
  for (auto _ : state) {
    ++k;
    const double s = std::sin(1e-3 * static_cast<double>(k));
    est.position_m = AxisVector(1e-4 * s, 0.5e-4 * s, 0.0);
    est.velocity_mps = AxisVector(1e-3 * s, 0.0, 0.0);
    est.flow_mps = AxisVector(3e-3, 0.0, 0.0);
    const Reference& ref = shaper.step_rate(AxisVector(s, 0.5, 0.0), true);
    benchmark::DoNotOptimize(stack.step(ref, est).alloc.current_a.data());
  }
  state.counters["allocations"] = static_cast<double>(ema::testing::allocations() - before);
}
BENCHMARK(BM_ControlStep)->Arg(1)->Arg(3)->ArgName("axes");

void BM_ControlStepWithEkf(benchmark::State& state) {
  ControlStack stack(stack_config(3));
  ReferenceShaper shaper({2e-3, 2e-2}, 3, 1e-3);
  shaper.reset(AxisVector::Zero());
  estimation::EstimatorConfig ec;  // 3 axes, 1 kHz loop, 100 Hz tracker, 10 um, 30 ms latency history
  estimation::EkfStateEstimator ekf(ec);
  PositionMeasurement m;
  ekf.reset(m);
  AxisVector u = AxisVector::Zero();
  std::int64_t k = 0;
  const long before = ema::testing::allocations();
  for (auto _ : state) {
    ++k;
    const std::int64_t t = k * 1'000'000;
    ekf.propagate(t, u);
    if (k % 10 == 0) {  // a 100 Hz frame, 10 ms old
      m.timestamp_ns = t - 10'000'000;
      m.sequence = static_cast<std::uint32_t>(k / 10);
      m.position_m = AxisVector(1e-5 * std::sin(1e-3 * static_cast<double>(k)), 0.0, 0.0);
      ekf.add_measurement(m);
    }
    const Reference& ref = shaper.step_rate(AxisVector(0.3, 0.0, 0.0), true);
    u = stack.step(ref, ekf.estimate()).applied_tpm;
    benchmark::DoNotOptimize(u.data());
  }
  state.counters["allocations"] = static_cast<double>(ema::testing::allocations() - before);
}
BENCHMARK(BM_ControlStepWithEkf);

}  // namespace
}  // namespace ema::control
