// Step-response figures of a current loop from sampled STATUS currents.
#include "tools/emactl/step_response.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ema::tools::emactl {
namespace {

std::vector<CurrentSample> first_order(double from, double to, double tau_s, double dt_s, double t_end_s) {
  std::vector<CurrentSample> s;
  for (double t = dt_s; t <= t_end_s + 1e-12; t += dt_s) s.push_back({t, to + (from - to) * std::exp(-t / tau_s)});
  return s;
}

TEST(EmactlStepResponse, FirstOrderLoopRisesInTauLnNine) {
  // 10 % to 90 % of a first-order step: tau (ln 0.9^-1... ) = tau ln 9 = 2.197 tau. Sampled every 1 ms
  // with linear interpolation the error is below a sample's share of the curvature (< 1 ms here).
  const double tau = 0.03;
  const StepResponse r = step_response(first_order(0.4, 0.5, tau, 1e-3, 0.5), 0.4, 0.5);
  ASSERT_TRUE(r.rise_time_s);
  EXPECT_NEAR(*r.rise_time_s, tau * std::log(9.0), 1e-3);
  EXPECT_NEAR(r.overshoot, 0.0, 1e-6);
  EXPECT_NEAR(r.steady_error_a, 0.0, 1e-6);
  EXPECT_NEAR(r.resolution_s, 1e-3, 1e-9);
}

TEST(EmactlStepResponse, UnderdampedLoopShowsItsOvershootAndSteadyError) {
  // x(t) = 1 - e^(-zeta w t) (cos wd t + zeta / sqrt(1 - zeta^2) sin wd t): peak overshoot
  // exp(-pi zeta / sqrt(1 - zeta^2)) = 16.3 % at zeta = 0.5. The loop settles 0.02 A short of 0.5 A.
  const double zeta = 0.5, w = 2 * M_PI * 20, wd = w * std::sqrt(1 - zeta * zeta);
  const double from = 0.4, final_a = 0.48;
  std::vector<CurrentSample> s;
  for (double t = 1e-4; t < 1.0; t += 1e-4) {
    const double x = 1 - std::exp(-zeta * w * t) * (std::cos(wd * t) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * t));
    s.push_back({t, from + (final_a - from) * x});
  }
  const StepResponse r = step_response(s, from, 0.5);
  // The overshoot is over the commanded step (0.1 A) beyond the final value: 0.163 x 0.08 / 0.1.
  EXPECT_NEAR(r.overshoot, std::exp(-M_PI * zeta / std::sqrt(1 - zeta * zeta)) * 0.08 / 0.1, 1e-3);
  EXPECT_NEAR(r.steady_error_a, -0.02, 1e-6);
}

TEST(EmactlStepResponse, LoopThatNeverReachesNinetyPercentHasNoRiseTime) {
  const StepResponse r = step_response(first_order(0.0, 0.2, 0.01, 1e-3, 0.2), 0.0, 0.5);
  EXPECT_FALSE(r.rise_time_s);
  EXPECT_NEAR(r.steady_error_a, -0.3, 1e-3);
}

}  // namespace
}  // namespace ema::tools::emactl
