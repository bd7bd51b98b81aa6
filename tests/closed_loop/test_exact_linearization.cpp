// Exact linearization (docs/physics.md section 2): with the true velocity and flow, no noise and a request
// within the cap, the closed loop follows tau2 y'' + tau1 y' + y = v, integrated here independently.
#include "closed_loop/sim_fixture.hpp"

#include "control/plant.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace ema::testing {
namespace {

TEST(ExactLinearization, ClosedLoopFollowsTheLinearModelDrivenByTheSameV) {
  firmware::Scenario cfg = shipped("feasible_eq29_1d.toml");
  cfg.estimator = firmware::EstimatorKind::kTruth;
  cfg.flow_knowledge = firmware::FlowKnowledge::kKnown;
  cfg.rate_hz = 10000.0;  // T = 1e-4 s: holding u over a period is a small effect (bounded below)
  cfg.sim.substep_s = 1e-5;
  cfg.sim.sensor.noise_sigma_m = 0.0;
  cfg.sim.sensor.latency_s = 0.0;
  cfg.sim.duration_s = 6.0;
  const SimRun r = run(cfg);
  const double T = 1.0 / cfg.rate_hz;
  const double tau1 = cfg.gains.tau1_s, tau2 = cfg.gains.tau2_s2;

  // Independent integration of tau2 y'' + tau1 y' + y = v_k over each period (v held), RK4 with 10
  // sub-steps, from the true state at the first closed-loop cycle.
  std::size_t first = 0;
  while (!running(r.samples[first])) ++first;
  double y = r.samples[first].truth->position_m[0], yd = r.samples[first].truth->velocity_mps[0];
  double max_dev = 0.0, max_v = 0.0, max_a = 0.0, max_jerk = 0.0;
  const control::PlantCoefficients& c = cfg.plant;
  for (std::size_t k = first; k + 1 < r.samples.size(); ++k) {
    const firmware::LogRow& s = r.samples[k];
    ASSERT_FALSE(s.record.saturated) << "the request must stay within the cap for this test";
    const double v = s.record.v_outer_m[0];
    auto f = [&](double yy, double yyd) { return (v - yy - tau1 * yyd) / tau2; };
    const double h = T / 10;
    for (int i = 0; i < 10; ++i) {
      const double k1y = yd, k1v = f(y, yd);
      const double k2y = yd + 0.5 * h * k1v, k2v = f(y + 0.5 * h * k1y, yd + 0.5 * h * k1v);
      const double k3y = yd + 0.5 * h * k2v, k3v = f(y + 0.5 * h * k2y, yd + 0.5 * h * k2v);
      const double k4y = yd + h * k3v, k4v = f(y + h * k3y, yd + h * k3v);
      y += h / 6 * (k1y + 2 * k2y + 2 * k3y + k4y);
      yd += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
    const firmware::LogRow& n = r.samples[k + 1];
    max_dev = std::max(max_dev, std::abs(n.truth->position_m[0] - y));
    // Trajectory figures for the bound: y', y'' and y''' = f'(w) w' (u is held within a period).
    const double acc = (n.truth->velocity_mps[0] - s.truth->velocity_mps[0]) / T;
    const double dw = acc - (n.truth->flow_mps[0] - s.truth->flow_mps[0]) / T;
    max_v = std::max(max_v, std::abs(s.truth->velocity_mps[0]));
    max_a = std::max(max_a, std::abs(acc));
    max_jerk = std::max(max_jerk, std::abs(control::drag_accel_slope(c, s.truth->velocity_mps[0] - s.truth->flow_mps[0]) * dw));
  }
  // Bound: with eps = y - y_lin, tau2 eps'' + tau1 eps' + eps = tau2 [y''(t) - y''(t_k)] + tau1 [y'(t) - y'(t_k)]
  // + [y(t) - y(t_k)] within each period, because the law makes the identity exact at t_k. That forcing is
  // at most F = T (tau2 max|y'''| + tau1 max|y''| + max|y'|). 1/(tau2 s^2 + tau1 s + 1) with g1 = g2 has a
  // double real pole, a non-negative impulse response and unit DC gain, so |eps| <= F. The figures come
  // from finite differences of the sampled truth, hence a factor 2 of margin.
  const double bound = 2.0 * T * (tau2 * max_jerk + tau1 * max_a + max_v);
  RecordProperty("max_deviation_m", std::to_string(max_dev));
  RecordProperty("bound_m", std::to_string(bound));
  EXPECT_LT(max_dev, bound);
  EXPECT_GT(bound, 0.0);
}

}  // namespace
}  // namespace ema::testing
