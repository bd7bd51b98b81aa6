// A step in the flow (eq. 30 halves it at 12 s) is followed, not mistaken for divergence.
#include "control/estimation/ekf_state_estimator.hpp"
#include "plant_sim.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ema::control::estimation {
namespace {

// Eq. 30 with v0 = 3 mm/s (the truth of both tests) through the filter `est`, for `cycles` cycles of the
// test plant; calls each(t) after every cycle. Returns the worst flow error from late_from_s on and
// whether the filter ever declared itself diverged.
struct HalvedFlowRun {
  double worst_late_mps = 0.0;
  bool ever_diverged = false;
};

template <class Each>
HalvedFlowRun run_halved_flow(EkfStateEstimator& est, int cycles, double late_from_s, Each each) {
  testing::SimSettings s;
  s.flow = FlowProfile{FlowKind::kPulsatileHalved, 0.003, 1.15, 1.0, 12.0};
  testing::PlantSim sim(s, 11u);
  est.reset(sim.capture());
  AxisVector u = testing::test_gradient(0.0);
  HalvedFlowRun r;
  for (int k = 1; k <= cycles; ++k) {
    testing::run_cycle(sim, est, u);
    const double t = to_seconds(sim.now_ns());
    u = testing::test_gradient(t);
    r.ever_diverged = r.ever_diverged || est.health().diverged;
    if (t >= late_from_s)
      r.worst_late_mps = std::max(r.worst_late_mps, std::abs(est.estimate().flow_mps(0) - sim.flow_mps(0)));
    each(t);
  }
  return r;
}

// Truth: eq. 30 with v0 = 3 mm/s, 100 Hz, 10 ms latency, 10 um; at 12 s mean and pulse halve, a step of
// 1.5 mm/s in the mean. The filter runs with a slow flow random walk (2e-9 m^2/s^3: over 1 s its mean's
// sigma grows by only sqrt(2e-9) = 45 um/s), so the step drives the innovations out of the gate within a
// few frames: the position error grows as 1.5 mm/s x t, and at 100 Hz it passes the 99.9 % gate
// (3.3 sigma of a ~12 um innovation, about 40 um) after ~30 ms, that is 3 frames. The filter re-opens the
// flow covariance after 2 gated frames and must then follow: within one cardiac period (1 s) after the
// step the flow error is back under 0.3 mm/s (10 % of v0, the convergence test's bound from a wrong
// start), and the filter never declares itself diverged (5 gated frames in a row).
TEST(EstimatorFlowStep, HalvedFlowIsFollowedWithoutDivergence) {
  EstimatorConfig cfg;
  cfg.axes = 1;
  cfg.flow_mean_noise_psd = 2e-9;
  cfg.flow_pulse_noise_psd = 2e-9;
  EkfStateEstimator est(cfg);
  const HalvedFlowRun r = run_halved_flow(est, 16000, 13.0, [](double) {});
  EXPECT_FALSE(r.ever_diverged);
  EXPECT_LT(r.worst_late_mps, 0.3e-3);
  EXPECT_GT(est.health().accepted, 1500u);  // 16 s of 100 Hz frames, nearly all accepted
}

// The same step with the shipped tuning (flow random walks 2e-8, the 99.9 % gate): the filter's flow is
// too certain to follow a 1.5 mm/s step within the gate, and the innovations' CUSUM must see it first
// (change_detector.hpp). After the step the prediction runs 1.5 mm/s fast: the position innovation grows
// by ~15 um per 10 ms frame against its ~12 um sigma, so z passes 1.3 (10 / (1.3 - 0.5) = 13 frames)
// within 2 frames and the sum reaches h = 10 within about 5 frames; the bound is 10 frames (100 ms)
// after the step. No alarm before it: the false-alarm interval is ~7e4 frames (12 min) and the run has
// 1200 before the step, so the chance of one is under 2 %. Once re-opened at the estimated change time
// the flow converges as from a wrong start: within half a cardiac period (the convergence test's stated
// time, 0.5 s), so from 12.1 + 0.5 s on the flow error stays under 0.3 mm/s (10 % of v0), and the filter
// never declares itself diverged.
TEST(EstimatorFlowStep, StepIsDetectedByTheCusumAndReconvergesWithTheShippedGate) {
  EstimatorConfig cfg;
  cfg.axes = 1;
  EkfStateEstimator est(cfg);
  double detected_at_s = -1.0;
  std::uint32_t alarms_before_step = 0;
  const HalvedFlowRun r = run_halved_flow(est, 15000, 12.6, [&](double t) {
    if (t < 12.0) alarms_before_step = est.flow_changes_detected();
    if (detected_at_s < 0.0 && est.flow_changes_detected() > alarms_before_step) detected_at_s = t;
  });
  std::printf("step detected at %.3f s; flow error after 12.6 s at most %.1f um/s; %u frames rejected\n",
              detected_at_s, r.worst_late_mps * 1e6, est.health().rejected_other);
  EXPECT_EQ(alarms_before_step, 0u);
  EXPECT_GE(detected_at_s, 12.0);
  EXPECT_LE(detected_at_s, 12.1);
  EXPECT_LT(r.worst_late_mps, 0.3e-3);
  EXPECT_FALSE(r.ever_diverged);
}

}  // namespace
}  // namespace ema::control::estimation
