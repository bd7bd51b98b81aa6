// The filter's drag is the vector plant's: it depends on the norm of the relative velocity over the axes.
#include "control/estimation/ekf_state_estimator.hpp"
#include "control/estimation/vector_drag.hpp"
#include "plant_sim.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace ema::control::estimation {
namespace {

// The slope the Jacobian uses against a central difference of the drag itself (step 1e-7 m/s: the
// difference's truncation error ~ h^2 |d3 drag| is far below the 1e-6 relative tolerance).
TEST(VectorDrag, SlopeIsTheDerivativeOfTheDragAlongItsAxis) {
  const PlantCoefficients c = coefficients(PhysicalParams{});
  for (const double w : {-4e-3, -1e-3, 5e-4, 2e-3, 1e-2}) {
    for (const double others : {1e-7, 4e-6, 1e-4}) {
      const double h = 1e-7;
      const double numeric = (vector_drag_accel(c, w + h, others) - vector_drag_accel(c, w - h, others)) / (2 * h);
      EXPECT_NEAR(vector_drag_slope(c, w, others), numeric, 1e-6 * std::abs(numeric)) << w << " " << others;
    }
  }
}

// With the other axes at rest in the blood the drag is plant.hpp's scalar drag, bit for bit.
TEST(VectorDrag, WithoutOtherAxesItIsTheScalarDragBitForBit) {
  const PlantCoefficients c = coefficients(PhysicalParams{});
  for (const double w : {-3e-3, 0.0, 1e-3, 7e-3}) {
    EXPECT_EQ(vector_drag_accel(c, w, 0.0), drag_accel(c, w));
    EXPECT_EQ(vector_drag_slope(c, w, 0.0), drag_accel_slope(c, w));
  }
}

// [m/s] Per-axis terminal relative velocity of n axes driven equally by gradient u: w g(sqrt(n) w) = -a5 u,
// by bisection (the drag is monotonic in w).
double terminal_velocity(const PlantCoefficients& c, int n, double u) {
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double w = 0.5 * (lo + hi);
    const double r = std::sqrt(static_cast<double>(n)) * w;
    const double drag = w * (c.a1 + c.a2 * r + c.a3 * r / (1.0 + c.a4 * std::sqrt(r)));
    (drag + c.a5 * u > 0.0 ? lo : hi) = w;
  }
  return 0.5 * (lo + hi);
}

// Three axes driven equally by 2 mT/m in still blood (the truth: the vector plant). The robot moves along
// the diagonal at the per-axis terminal velocity w3 of w g(sqrt(3) w) = -a5 u; an axis-by-axis drag would
// put it at w1 of w g(w) = -a5 u. The filter sees velocity through the position, so a drag model that is
// wrong shows in its flow states, which absorb the difference: a per-axis model would estimate a flow of
// w3 - w1 (about -19 um/s here; computed below). The vector model must estimate the true 0 within half
// of that. Noise: at sigma 0.1 um and 100 Hz the flow's 1-sigma is ~15 um/s with a correlation time of
// ~10 ms (bandwidth (q / sigma^2 T)^(1/4) = 119 rad/s), so its mean over the last 5 s (~500 independent
// samples) is known to < 1 um/s.
TEST(VectorDrag, FilterOfThreeAxesFindsNoFlowWhereAPerAxisDragWouldSeeOne) {
  const PlantCoefficients c = coefficients(PhysicalParams{});
  constexpr double kU = 2e-3;
  const double w3 = terminal_velocity(c, 3, kU), w1 = terminal_velocity(c, 1, kU);
  testing::SimSettings s;
  s.axes = 3;
  s.sigma_m = 1e-7;
  s.flow = FlowProfile{FlowKind::kConstant, 0.0, 0.0, 1.0, 12.0};
  s.vector_drag = true;
  testing::PlantSim sim(s, 5u);
  EstimatorConfig cfg;
  cfg.measurement_sigma_m = 1e-7;
  cfg.flow_model = FlowModel::kRandomWalk;
  EkfStateEstimator est(cfg);
  est.reset(sim.capture());
  const AxisVector u = AxisVector::Constant(kU);
  AxisVector flow_sum = AxisVector::Zero();
  long n = 0;
  for (int k = 1; k <= 10000; ++k) {
    testing::run_cycle(sim, est, u);
    if (k <= 5000) continue;
    flow_sum += est.estimate().flow_mps;
    ++n;
  }
  const AxisVector flow = flow_sum / static_cast<double>(n);
  std::printf("terminal velocity %.2f um/s (per-axis drag: %.2f); mean flow estimate %.2f %.2f %.2f um/s\n",
              w3 * 1e6, w1 * 1e6, flow(0) * 1e6, flow(1) * 1e6, flow(2) * 1e6);
  EXPECT_NEAR(sim.truth()[0].s.velocity_mps, w3, 1e-3 * w3);  // the truth is the vector plant
  for (int a = 0; a < 3; ++a) EXPECT_LT(std::abs(flow(a)), 0.5 * std::abs(w3 - w1)) << "axis " << a;
  EXPECT_FALSE(est.health().diverged);
}

}  // namespace
}  // namespace ema::control::estimation
