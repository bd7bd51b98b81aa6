// Convergence from a wrong initial flow.
#include "control/estimation/ekf_state_estimator.hpp"
#include "plant_sim.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace ema::control::estimation {
namespace {

// Truth: eq. 29 with v0 = 3 mm/s, 100 Hz, 10 ms latency, 10 um; the filter starts with flow 0 (wrong by
// the whole 3 mm/s mean and the 3.45 mm/s pulse).
// Stated time, 0.5 s. The priors (20 mm/s) are wide against the truth, so the filter soon behaves as a
// least-squares fit of the model to the frames; the instantaneous flow is the local slope of the
// position less the known slip, and mean and harmonic separate once the pulse has swept from its mean
// through its peak, a quarter period (0.25 s) of a 1 Hz heart; a second quarter lets the harmonic
// phase settle. After that the error is the steady-state one, 1-sigma about 90 um/s (accuracy test),
// so it stays below 3.3 sigma = 0.3 mm/s (10 % of v0) with probability 0.999 per sample; the
// correlation time of the error (1 / bandwidth, ~70 ms) leaves ~40 independent samples in 2.5 s.
TEST(EstimatorConvergence, WrongInitialFlowConvergesWithinHalfACardiacPeriod) {
  testing::SimSettings s;
  s.axes = 3;
  testing::PlantSim sim(s, 7u);
  EstimatorConfig cfg;
  cfg.flow_prior_mps = 0.0;
  // The heart rate known (a range of one point): the flow's convergence alone. Acquiring an unknown rate
  // takes the rate tracker's lock time on top (test_estimator_heart_rate.cpp).
  cfg.heart_rate_min_hz = cfg.heart_rate_max_hz = cfg.heart_rate_hz;
  EkfStateEstimator est(cfg);
  est.reset(sim.capture());
  AxisVector u = testing::test_gradient(0.0);
  double worst_after_mps = 0.0;
  double initial_error_mps = 0.0;
  for (int k = 1; k <= 3000; ++k) {
    testing::run_cycle(sim, est, u);
    const double t = to_seconds(sim.now_ns());
    u = testing::test_gradient(t);
    for (int a = 0; a < s.axes; ++a) {
      const double err = std::abs(est.estimate().flow_mps(a) - sim.flow_mps(a));
      if (k == 1) initial_error_mps = std::max(initial_error_mps, err);
      if (t >= 0.5) worst_after_mps = std::max(worst_after_mps, err);
    }
  }
  EXPECT_GT(initial_error_mps, 2.5e-3);  // the start really is wrong by about v0
  EXPECT_LT(worst_after_mps, 0.3e-3);
  EXPECT_FALSE(est.health().diverged);
}

}  // namespace
}  // namespace ema::control::estimation
