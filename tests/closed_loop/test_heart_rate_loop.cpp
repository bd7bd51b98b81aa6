// Tracking under a drifting heart rate with beat-to-beat variability and a waveform with harmonics
// (control/flow.hpp), with the truth estimator: the error stays within what holding u over a loop period
// allows, derived below from the linear error dynamics of the law (docs/physics.md section 2).
#include "closed_loop/sim_fixture.hpp"

#include "control/plant.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace ema::testing {
namespace {

/// The error dynamics of the GLC with PI, tau2 e'' + tau1 e' + (1 + Kc) e + Ki I = -d, I' = e, integrated
/// by RK4 from (I, e, e') without forcing; returns e at each multiple of period_s up to cycles periods.
std::vector<double> free_error(const control::GlcGains& g, double e0, double de0, double period_s, std::size_t cycles) {
  double i = 0.0, e = e0, de = de0;
  const auto f = [&g](double ii, double ee, double dd) {
    return (-g.tau1_s * dd - (1.0 + g.kc) * ee - g.ki_per_s * ii) / g.tau2_s2;
  };
  std::vector<double> out{e};
  const int sub = 10;
  const double h = period_s / sub;
  for (std::size_t k = 0; k < cycles; ++k) {
    for (int s = 0; s < sub; ++s) {
      const double k1i = e, k1e = de, k1d = f(i, e, de);
      const double k2i = e + 0.5 * h * k1e, k2e = de + 0.5 * h * k1d,
                   k2d = f(i + 0.5 * h * k1i, e + 0.5 * h * k1e, de + 0.5 * h * k1d);
      const double k3i = e + 0.5 * h * k2e, k3e = de + 0.5 * h * k2d,
                   k3d = f(i + 0.5 * h * k2i, e + 0.5 * h * k2e, de + 0.5 * h * k2d);
      const double k4i = e + h * k3e, k4e = de + h * k3d, k4d = f(i + h * k3i, e + h * k3e, de + h * k3d);
      i += h / 6 * (k1i + 2 * k2i + 2 * k3i + k4i);
      e += h / 6 * (k1e + 2 * k2e + 2 * k3e + k4e);
      de += h / 6 * (k1d + 2 * k2d + 2 * k3d + k4d);
    }
    out.push_back(e);
  }
  return out;
}

TEST(HeartRateLoop, DriftingRateWithHarmonicsIsTrackedWithinTheHoldBound) {
  firmware::Scenario cfg = shipped("feasible_eq29_1d.toml");
  cfg.estimator = firmware::EstimatorKind::kTruth;
  cfg.flow_knowledge = firmware::FlowKnowledge::kKnown;
  control::FlowProfile& flow = cfg.sim.flow;
  // 1.0 Hz drifting to 1.4 Hz over the 20 s, beats varying by up to 5 % of a beat, and a waveform with two
  // harmonics: peak at most 3 mm/s (1 + 0.9 + 0.3 + 0.15) = 7.05 mm/s, within the cap with the reference's
  // 2 mm/s on top (about 9.2e-3 T/m, docs/physics.md section 4).
  flow.pulse_amplitude = 0.9;
  flow.rate_drift_hz_per_s = 0.02;
  flow.beat_variability = 0.05;
  flow.beat_seed = 3;
  flow.harmonic_amplitude = {0.3, 0.15, 0.0, 0.0};
  flow.harmonic_phase_rad = {0.5, -1.0, 0.0, 0.0};
  const SimRun r = run(cfg);
  ASSERT_EQ(r.summary.verdict, firmware::Verdict::kTracked) << r.summary.reason;
  const double T = cfg.period_s();
  const control::GlcGains& g = cfg.gains;

  std::size_t first = 0;
  while (!running(r.samples[first])) ++first;
  // Forcing of the error dynamics. The law makes tau2 y'' + tau1 y' + y = v_k exact at each cycle t_k and
  // holds u (and v_k) over the period; with V(t) the outer loop's v in continuous time, the plant follows
  //   tau2 y'' + tau1 y' + y = V + d,   d = [tau2 y'' + tau1 y' + y]_{t_k}^{t} + (v_k - V(t)),
  // so e = y_d - y obeys tau2 e'' + tau1 e' + (1 + Kc) e + Ki integral(e) = -d, and over period k
  //   |d| <= F_k = T (tau2 |y'''| + tau1 |y''| + |y'|)       (the held u; y''' = D'(w) w')
  //              + |v_{k+1} - v_k|                         (V moving within the period)
  //              + Ki (T / 2) sum_{j <= k} |e_{j+1} - e_j|   (the integral summed per cycle, cumulative).
  const auto err = [](const firmware::LogRow& s) { return s.record.yd_m[0] - s.truth->position_m[0]; };
  const std::size_t cycles = r.samples.size() - first;
  std::vector<double> forcing(cycles, 0.0);
  double variation = 0.0;
  for (std::size_t k = first; k + 1 < r.samples.size(); ++k) {
    const firmware::LogRow &s = r.samples[k], &n = r.samples[k + 1];
    ASSERT_FALSE(s.record.saturated) << "the request must stay within the cap for this bound";
    const double acc = (n.truth->velocity_mps[0] - s.truth->velocity_mps[0]) / T;
    const double dw = acc - (n.truth->flow_mps[0] - s.truth->flow_mps[0]) / T;
    const double jerk = control::drag_accel_slope(cfg.plant, s.truth->velocity_mps[0] - s.truth->flow_mps[0]) * dw;
    variation += std::abs(err(n) - err(s));
    forcing[k - first] =
        T * (g.tau2_s2 * std::abs(jerk) + g.tau1_s * std::abs(acc) + std::abs(s.truth->velocity_mps[0])) +
        std::abs(n.record.v_outer_m[0] - s.record.v_outer_m[0]) + g.ki_per_s * 0.5 * T * variation;
  }
  // Then |e_k - e_free_k| <= sum_j |h(t_k - t_j)| F_j T, h the impulse response from d to e (the free
  // response from e'(0+) = -1/tau2), e_free the response to the state at arming (the integral reset, e and
  // e' as logged): the robot drifts with the blood before the loop arms, so e' starts at y_d' - y' != 0.
  // h decays as exp(-7.04 t) (the slowest closed-loop pole, control/pid_baseline.hpp): 4 s of it leave
  // out less than exp(-28) of it.
  const auto memory = static_cast<std::size_t>(4.0 / T);
  const std::vector<double> h = free_error(g, 0.0, -1.0 / g.tau2_s2, T, memory);
  const firmware::LogRow& a = r.samples[first];
  const std::vector<double> e_free = free_error(g, err(a), a.record.yd_dot_mps[0] - a.truth->velocity_mps[0], T, cycles);
  // The figures come from finite differences of the sampled run and the convolution is a Riemann sum: a
  // factor 2 of margin.
  double worst = 0.0, worst_share = 0.0, largest_bound = 0.0;
  for (std::size_t k = 0; k < cycles; ++k) {
    double bound = 0.0;
    for (std::size_t j = k > memory ? k - memory : 0; j < k; ++j) bound += std::abs(h[k - j]) * forcing[j] * T;
    bound *= 2.0;
    const double forced = std::abs(err(r.samples[first + k]) - e_free[k]);
    EXPECT_LE(forced, bound) << "cycle " << k << " after arming";
    worst = std::max(worst, forced);
    largest_bound = std::max(largest_bound, bound);
    if (bound > 0.0) worst_share = std::max(worst_share, forced / bound);
  }
  RecordProperty("worst_forced_error_m", std::to_string(worst));
  RecordProperty("largest_bound_m", std::to_string(largest_bound));
  RecordProperty("worst_share_of_bound", std::to_string(worst_share));
  RecordProperty("rms_error_m", std::to_string(r.summary.rms_error_m));
  EXPECT_GT(worst, 0.0);
}

TEST(HeartRateLoop, TheProfileReachesThePlant) {
  // The same run's true flow follows the configured profile at every cycle (the keys reach the plant, not
  // only the struct): the logged flow is the profile at the cycle's time.
  firmware::Scenario cfg = shipped("feasible_eq29_1d.toml");
  cfg.estimator = firmware::EstimatorKind::kTruth;
  cfg.sim.flow.rate_drift_hz_per_s = 0.02;
  cfg.sim.flow.beat_variability = 0.05;
  cfg.sim.flow.harmonic_amplitude = {0.3, 0.0, 0.0, 0.0};
  cfg.sim.duration_s = 5.0;
  const SimRun r = run(cfg);
  for (const firmware::LogRow& s : r.samples)
    ASSERT_EQ(s.truth->flow_mps[0], cfg.sim.flow.velocity_mps(control::to_seconds(s.record.t_ns))) << s.record.t_ns;
}

}  // namespace
}  // namespace ema::testing
