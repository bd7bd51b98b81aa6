// Estimation accuracy on the reference case: 100 Hz tracker, 10 ms latency, sigma 10 um, eq. 29 flow
// with v0 = 3 mm/s.
#include "control/estimation/ekf_state_estimator.hpp"
#include "plant_sim.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace ema::control::estimation {
namespace {

using testing::PlantSim;
using testing::SimSettings;

struct RmsErrors {
  double velocity_mps = 0.0;
  double flow_mps = 0.0;
  double position_m = 0.0;
  double velocity_sigma_mps = 0.0;  // RMS over the same cycles of the filter's own 1-sigma
  double flow_sigma_mps = 0.0;
};

// Runs 3 axes for duration_s and returns the RMS error of the estimate the loop sees each cycle, over
// the cycles after settle_s.
RmsErrors run_reference_case(const EstimatorConfig& cfg, double duration_s, double settle_s) {
  SimSettings s;
  s.axes = 3;
  PlantSim sim(s, 2024u);
  EkfStateEstimator est(cfg);
  est.reset(sim.capture());
  double sv = 0.0, sf = 0.0, sp = 0.0, ssv = 0.0, ssf = 0.0;
  long n = 0;
  AxisVector u = testing::test_gradient(0.0);
  const auto cycles = static_cast<long>(duration_s * 1000.0);
  for (long k = 1; k <= cycles; ++k) {
    testing::run_cycle(sim, est, u);
    const double t = to_seconds(sim.now_ns());
    u = testing::test_gradient(t);
    if (t < settle_s) continue;
    const StateEstimate e = est.estimate();
    const EstimatorHealth h = est.health();
    for (int a = 0; a < s.axes; ++a) {
      const auto& tr = sim.truth()[static_cast<std::size_t>(a)];
      const double ev = e.velocity_mps(a) - tr.s.velocity_mps;
      const double ef = e.flow_mps(a) - sim.flow_mps(a);
      const double ep = e.position_m(a) - tr.s.position_m;
      sv += ev * ev;
      sf += ef * ef;
      sp += ep * ep;
      ssv += h.velocity_sigma_mps(a) * h.velocity_sigma_mps(a);
      ssf += h.flow_sigma_mps(a) * h.flow_sigma_mps(a);
      ++n;
    }
  }
  const auto nd = static_cast<double>(n);
  return {std::sqrt(sv / nd), std::sqrt(sf / nd), std::sqrt(sp / nd), std::sqrt(ssv / nd),
          std::sqrt(ssf / nd)};
}

void print(const char* name, const RmsErrors& e) {
  std::printf("%s: RMS error position %.2f um, velocity %.1f um/s, flow %.1f um/s "
              "(filter sigma: velocity %.1f um/s, flow %.1f um/s)\n",
              name, e.position_m * 1e6, e.velocity_mps * 1e6, e.flow_mps * 1e6,
              e.velocity_sigma_mps * 1e6, e.flow_sigma_mps * 1e6);
}

// Derived bound. The periodic model holds eq. 29 exactly (m = v0, h1 = 1.15 v0 sin(2 pi t)), so the
// truth has no process noise and the error is driven by the measurement noise alone; the filter's
// covariance also carries its process noise, so the error variance lies below it:
//   RMS error < RMS of the filter's own sigma, for velocity and flow.
// The sigma itself cannot be below that of the flow alone as a random walk of density
// q_f = q_mean + q_pulse = 4e-8 m^2/s^3 seen through position with measurement density
// R_c = sigma^2 T = (10e-6)^2 * 0.01 = 1e-12 m^2 s (continuous limit: filter bandwidth
// (q_f / R_c)^(1/4) = 14 rad/s << 628 rad/s sampling). That double integrator's steady state is
// P_ff = sqrt(2) q_f^(3/4) R_c^(1/4) = 1.414 * 2.84e-6 * 1e-3 = 4.0e-9 m^2/s^2: sigma_f >= 63 um/s.
// The harmonic's phase drift (omega h2) and the slip noise (q_accel / (2 |a1|) = (57 um/s)^2 on the
// velocity) only add to it; the bound of 100 um/s (3 % of v0) is the figure the filter must reach.
TEST(EstimatorAccuracy, ReferenceCaseErrorsBelowFilterSigmaAndDerivedFigure) {
  const RmsErrors e = run_reference_case(EstimatorConfig{}, 20.0, 2.0);
  print("periodic model (default)", e);
  EXPECT_LT(e.flow_mps, e.flow_sigma_mps);
  EXPECT_LT(e.velocity_mps, e.velocity_sigma_mps);
  EXPECT_GT(e.flow_sigma_mps, 63e-6);
  EXPECT_LT(e.flow_mps, 100e-6);
  EXPECT_LT(e.velocity_mps, 100e-6);
}

// The random-walk model lags a sinusoid. As a position-velocity loop with natural frequency
// w_n = (q / R_c)^(1/4) it leaves a velocity error (s + sqrt(2) w_n) s / (s^2 + sqrt(2) w_n s + w_n^2)
// times the flow: about sqrt(2) w / w_n of it at w << w_n. With q raised to 1e-6 to follow the pulse,
// w_n = 32 rad/s and the 1 Hz pulse of amplitude 1.15 * 3 mm/s leaves sqrt(2) * 6.28 / 31.6 * 3.45 mm/s
// = 0.97 mm/s peak, 0.69 mm/s RMS, before the extrapolation over the 10..20 ms latency. (To bring it
// under 68 um/s w_n would need 320 rad/s, q = 0.01, whose noise alone is 6.7 mm/s.) The gate is opened
// so the filter keeps the measurements its lag makes improbable.
TEST(EstimatorAccuracy, PeriodicModelTracksPulsatileFlowBetterThanRandomWalk) {
  EstimatorConfig rw;
  rw.flow_model = FlowModel::kRandomWalk;
  rw.flow_mean_noise_psd = 1e-6;
  rw.gate_nis = 1e3;
  const RmsErrors e_rw = run_reference_case(rw, 12.0, 2.0);
  print("random-walk model (q 1e-6)", e_rw);
  EXPECT_GT(e_rw.flow_mps, 0.5 * 0.69e-3);
  EXPECT_GT(e_rw.flow_mps, 100e-6);
}

// With the flow pinned to 0 the flow error is the flow itself: RMS of v0 (1 + 1.15 sin) is
// v0 sqrt(1 + 1.15^2 / 2) = 3 mm/s * 1.289 = 3.87 mm/s. The gate is opened so that the filter keeps
// using the measurements it cannot explain.
TEST(EstimatorAccuracy, ZeroFlowModelFlowErrorIsTheFlowItself) {
  EstimatorConfig zero;
  zero.flow_model = FlowModel::kZero;
  zero.gate_nis = 1e3;
  const RmsErrors e_zero = run_reference_case(zero, 12.0, 2.0);
  print("zero-flow model", e_zero);
  EXPECT_NEAR(e_zero.flow_mps, 3.87e-3, 0.02 * 3.87e-3);
}

}  // namespace
}  // namespace ema::control::estimation
