// The PID baseline's gains: same closed-loop bandwidth as the GLC, derived on the plant at rest.
#include "control/pid_baseline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

namespace ema::control {
namespace {

const PlantCoefficients kPlant = coefficients(PhysicalParams{});
const GlcGains kGlc = derive_gains({0.05, 0.05, 0.1, IntegralRule::kImc});

double glc_t_magnitude(double w) {
  const std::complex<double> s(0.0, w);
  const std::complex<double> num = kGlc.tau1_s * s * s + (1.0 + kGlc.kc) * s + kGlc.ki_per_s;
  return std::abs(num / (kGlc.tau2_s2 * s * s * s + num));
}

TEST(PidGains, BandwidthFactorSolvesTheMinus3dBQuartic) {
  // |T_pid(jw)|^2 = (1 + 16 x^2)/(1 + 4 x^2)^2 = 1/2 at x = w tau_c  <=>  16 x^4 - 24 x^2 - 1 = 0.
  const double x = simc_bandwidth_factor();
  EXPECT_NEAR(16.0 * std::pow(x, 4) - 24.0 * x * x - 1.0, 0.0, 1e-12);
  EXPECT_NEAR((1.0 + 16.0 * x * x) / std::pow(1.0 + 4.0 * x * x, 2), 0.5, 1e-12);
}

TEST(PidGains, GlcBandwidthIsWhereItsComplementarySensitivityFallsTo3dB) {
  const double wb = glc_bandwidth_rad_s(kGlc);
  EXPECT_NEAR(glc_t_magnitude(wb), 1.0 / std::sqrt(2.0), 1e-9);
  // It is the first crossing: below it, |T| stays above the -3 dB level (it peaks above 1 first).
  for (double w = 0.01; w < 0.999 * wb; w *= 1.05) EXPECT_GT(glc_t_magnitude(w), 1.0 / std::sqrt(2.0)) << w;
  // And it lies beyond the magnitude of every GLC pole (|p| <= 23.8 rad/s), as a resonant loop's does.
  const ClosedLoopPoles p = closed_loop_poles(kGlc);
  for (int i = 0; i < 3; ++i) EXPECT_LT(std::hypot(p.re[i], p.im[i]), wb);
}

TEST(PidGains, PidOnThePlantAtRestHasTheGlcBandwidth) {
  const auto g = derive_pid_gains(kPlant, kGlc);
  ASSERT_TRUE(g.has_value());
  EXPECT_NEAR(g->bandwidth_rad_s, glc_bandwidth_rad_s(kGlc), 1e-9);
  // The design claim, checked on the closed loop of the plant a5/(s (s - a1)) with the parallel gains.
  EXPECT_NEAR(pid_bandwidth_rad_s(kPlant, *g), g->bandwidth_rad_s, 1e-6 * g->bandwidth_rad_s);
}

TEST(PidGains, GainsAreTheSimcRuleInParallelForm) {
  const auto g = derive_pid_gains(kPlant, kGlc);
  ASSERT_TRUE(g.has_value());
  // K = a5 / -a1, T = -1/a1, Kc = 1/(K tau_c), Ti = 4 tau_c, Td = T;
  // parallel: Kp = Kc (1 + Td/Ti), Ki = Kc/Ti, Kd = Kc Td.
  const double k = kPlant.a5 / -kPlant.a1;
  const double t = -1.0 / kPlant.a1;
  const double kc = 1.0 / (k * g->tau_c_s);
  EXPECT_NEAR(g->tau_c_s, simc_bandwidth_factor() / g->bandwidth_rad_s, 1e-15);
  EXPECT_NEAR(g->kp_tpm_per_m, kc * (1.0 + t / (4.0 * g->tau_c_s)), 1e-9);
  EXPECT_NEAR(g->ki_tpm_per_m_s, kc / (4.0 * g->tau_c_s), 1e-9);
  EXPECT_NEAR(g->kd_tpm_per_mps, kc * t, 1e-12);
}

TEST(PidGains, ClosedLoopAtRestIsTheCancelledDragPoleAndADoublePole) {
  const auto g = derive_pid_gains(kPlant, kGlc);
  ASSERT_TRUE(g.has_value());
  // s^2 (s - a1) + a5 (Kd s^2 + Kp s + Ki) must equal (s - a1) (s + 1/(2 tau_c))^2: the derivative zero
  // cancels the drag pole and the rest is the SIMC double pole.
  const double p = 1.0 / (2.0 * g->tau_c_s);
  const double c2 = -kPlant.a1 + kPlant.a5 * g->kd_tpm_per_mps;
  const double c1 = kPlant.a5 * g->kp_tpm_per_m;
  const double c0 = kPlant.a5 * g->ki_tpm_per_m_s;
  EXPECT_NEAR(c2, 2.0 * p - kPlant.a1, 1e-9 * c2);
  EXPECT_NEAR(c1, p * p - 2.0 * p * kPlant.a1, 1e-9 * c1);
  EXPECT_NEAR(c0, -kPlant.a1 * p * p, 1e-9 * c0);
}

TEST(PidGains, RefusedWithoutDragOrAuthority) {
  PlantCoefficients no_drag = kPlant;
  no_drag.a1 = 0.0;
  EXPECT_FALSE(derive_pid_gains(no_drag, kGlc).has_value());
  PlantCoefficients no_authority = kPlant;
  no_authority.a5 = 0.0;
  EXPECT_FALSE(derive_pid_gains(no_authority, kGlc).has_value());
}

}  // namespace
}  // namespace ema::control
