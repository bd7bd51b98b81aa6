// A step in the flow (eq. 30 halves it at 12 s) is followed, not mistaken for divergence.
#include "control/estimation/ekf_state_estimator.hpp"
#include "plant_sim.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace ema::control::estimation {
namespace {

// Truth: eq. 30 with v0 = 3 mm/s, 100 Hz, 10 ms latency, 10 um; at 12 s mean and pulse halve, a step of
// 1.5 mm/s in the mean. The filter runs with a slow flow random walk (2e-9 m^2/s^3: over 1 s its mean's
// sigma grows by only sqrt(2e-9) = 45 um/s), so the step drives the innovations out of the gate within a
// few frames: the position error grows as 1.5 mm/s x t, and at 100 Hz it passes the 99.9 % gate
// (3.3 sigma of a ~12 um innovation, about 40 um) after ~30 ms, that is 3 frames. The filter re-opens the
// flow covariance after 2 gated frames and must then follow: within one cardiac period (1 s) after the
// step the flow error is back under 0.3 mm/s (10 % of v0, the convergence test's bound from a wrong
// start), and the filter never declares itself diverged (5 gated frames in a row).
TEST(EstimatorFlowStep, HalvedFlowIsFollowedWithoutDivergence) {
  testing::SimSettings s;
  s.flow = FlowProfile{FlowKind::kPulsatileHalved, 0.003, 1.15, 1.0, 12.0};
  testing::PlantSim sim(s, 11u);
  EstimatorConfig cfg;
  cfg.axes = 1;
  cfg.flow_mean_noise_psd = 2e-9;
  cfg.flow_pulse_noise_psd = 2e-9;
  EkfStateEstimator est(cfg);
  est.reset(sim.capture());
  AxisVector u = testing::test_gradient(0.0);
  double worst_late_mps = 0.0;
  bool ever_diverged = false;
  for (int k = 1; k <= 16000; ++k) {
    testing::run_cycle(sim, est, u);
    const double t = to_seconds(sim.now_ns());
    u = testing::test_gradient(t);
    ever_diverged = ever_diverged || est.health().diverged;
    if (t >= 13.0) worst_late_mps = std::max(worst_late_mps, std::abs(est.estimate().flow_mps(0) - sim.flow_mps(0)));
  }
  EXPECT_FALSE(ever_diverged);
  EXPECT_LT(worst_late_mps, 0.3e-3);
  EXPECT_GT(est.health().accepted, 1500u);  // 16 s of 100 Hz frames, nearly all accepted
}

}  // namespace
}  // namespace ema::control::estimation
