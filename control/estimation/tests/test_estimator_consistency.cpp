// Statistical consistency: on the noise it is tuned for, the filter's covariance describes its errors.
#include "control/chi_square.hpp"
#include "control/estimation/ekf_state_estimator.hpp"
#include "plant_sim.hpp"

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

namespace ema::control::estimation {
namespace {

// Monte Carlo NEES. Truth follows the filter's own model (plant_sim.hpp, stochastic mode: the flow is
// m + h1 with the configured random walks, white acceleration noise of the configured density) from an
// initial state drawn from the filter's prior, measured at 100 Hz with 10 ms latency and sigma 10 um.
// The truth's heart rate is the model's, so the filter is given it (a range of one point): this is the
// consistency of the Kalman filter on its own model; with one harmonic its used states are the first 5
// (the second harmonic's are pinned to 0 with zero covariance).
// If the filter is consistent, NEES = e' P^-1 e of each axis at the end of each run is chi-square with
// 5 degrees of freedom; runs and axes are independent, so the sum of N = 30 runs x 3 axes = 90 samples
// is chi-square(450), and the average NEES lies, with 95 % probability, within
// [chi2_0.025(450), chi2_0.975(450)] / 90. Wilson-Hilferty with z = -/+1.96: 450 (1 - 2/4050 -/+ 1.96
// sqrt(2/4050))^3 = 450 * 0.956^3 .. 450 * 1.043^3 = 393 .. 511, i.e. [4.37, 5.67] per sample.
TEST(EstimatorConsistency, AverageNeesWithinChiSquareBounds) {
  constexpr int kRuns = 30;
  constexpr int kAxes = 3;
  constexpr int kCycles = 1500;  // 1.5 s: the flow states have forgotten most of their prior
  EstimatorConfig cfg;
  cfg.heart_rate_min_hz = cfg.heart_rate_max_hz = cfg.heart_rate_hz;
  constexpr int kUsed = 5;  // p, v, m, c1, s1
  testing::SimSettings s;
  s.axes = kAxes;
  s.stochastic = true;
  s.heart_rate_hz = cfg.heart_rate_hz;
  s.q_accel = cfg.accel_noise_psd;
  s.q_mean = cfg.flow_mean_noise_psd;
  s.q_pulse = cfg.flow_pulse_noise_psd;
  s.sigma_m = cfg.measurement_sigma_m;

  double nees_sum = 0.0;
  for (int run = 0; run < kRuns; ++run) {
    testing::PlantSim sim(s, 1000u + static_cast<unsigned>(run));
    for (auto& tr : sim.truth()) {
      tr.s.velocity_mps = cfg.velocity_prior_sigma_mps * sim.normal();
      tr.m = cfg.flow_prior_mps + cfg.flow_prior_sigma_mps * sim.normal();
      tr.h1 = cfg.pulse_prior_sigma_mps * sim.normal();
      tr.h2 = cfg.pulse_prior_sigma_mps * sim.normal();
    }
    auto est = std::make_unique<EkfStateEstimator>(cfg);
    est->reset(sim.capture());
    AxisVector u = testing::test_gradient(0.0);
    for (int k = 1; k <= kCycles; ++k) {
      testing::run_cycle(sim, *est, u);
      u = testing::test_gradient(to_seconds(sim.now_ns()));
    }
    for (int a = 0; a < kAxes; ++a) {
      const auto& tr = sim.truth()[static_cast<std::size_t>(a)];
      Eigen::Matrix<double, kUsed, 1> truth;
      truth << tr.s.position_m, tr.s.velocity_mps, tr.m, tr.h1, tr.h2;
      const Eigen::Matrix<double, kUsed, 1> e = est->axis_state(a).head<kUsed>() - truth;
      const Eigen::Matrix<double, kUsed, kUsed> p = est->axis_covariance(a).topLeftCorner<kUsed, kUsed>();
      nees_sum += e.dot(p.ldlt().solve(e));
    }
  }
  const double n = kRuns * kAxes;
  const double dof = n * kUsed;
  const double lo = chi_square_quantile(dof, -1.96) / n;
  const double hi = chi_square_quantile(dof, 1.96) / n;
  const double avg = nees_sum / n;
  std::printf("average NEES %.3f over %d samples (95 %% bounds [%.3f, %.3f], expected %d)\n", avg,
              static_cast<int>(n), lo, hi, kUsed);
  EXPECT_GT(avg, lo);
  EXPECT_LT(avg, hi);
}

}  // namespace
}  // namespace ema::control::estimation
