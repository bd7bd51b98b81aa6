#include "control/tuning.hpp"

#include <gtest/gtest.h>

#include <complex>

namespace ema::control {
namespace {

TEST(Tuning, ImcGainsFollowEquations24To27) {
  const GlcGains g = derive_gains({0.05, 0.05, 0.1, IntegralRule::kImc});
  EXPECT_DOUBLE_EQ(g.tau1_s, 0.1);      // g1 + g2
  EXPECT_DOUBLE_EQ(g.tau2_s2, 0.0025);  // g1 g2
  EXPECT_DOUBLE_EQ(g.kc, 1.0);          // (g1 + g2) / tau
  EXPECT_DOUBLE_EQ(g.ki_per_s, 10.0);   // Kc / (g1 + g2) = 1 / tau
}

TEST(Tuning, PaperLiteralRuleWithFastTuningIsUnstable) {
  // Ki = 1/(g1 g2) = 400; tau1 (1 + Kc) = 0.1 * 2 = 0.2 < tau2 Ki = 0.0025 * 400 = 1 (docs/physics.md section 3).
  const StabilityReport r = check_stability(derive_gains({0.05, 0.05, 0.1, IntegralRule::kPaperLiteral}));
  EXPECT_FALSE(r.stable);
  EXPECT_DOUBLE_EQ(r.lhs, 0.2);
  EXPECT_DOUBLE_EQ(r.rhs, 1.0);
  EXPECT_NE(r.message.find("0.2"), std::string::npos);
  EXPECT_NE(r.message.find("must exceed"), std::string::npos);
}

TEST(Tuning, ImcRuleIsStableForEveryPositiveTuning) {
  // tau1 (1 + Kc) - tau2 Ki = (g1+g2)(1 + (g1+g2)/tau) - g1 g2 / tau > 0 since (g1+g2)^2 > g1 g2.
  for (double g1 : {0.001, 0.05, 1.0, 5.0})
    for (double g2 : {0.002, 0.05, 2.0})
      for (double tau : {0.01, 0.1, 10.0}) {
        const StabilityReport r = check_stability(derive_gains({g1, g2, tau, IntegralRule::kImc}));
        EXPECT_TRUE(r.stable) << g1 << " " << g2 << " " << tau;
      }
}

TEST(Tuning, ClosedLoopPolesAreRootsOfTheErrorDynamics) {
  const GlcGains g = derive_gains({0.05, 0.05, 0.1, IntegralRule::kImc});
  const ClosedLoopPoles p = closed_loop_poles(g);
  for (int i = 0; i < 3; ++i) {
    const std::complex<double> s(p.re[i], p.im[i]);
    const std::complex<double> q = g.tau2_s2 * s * s * s + g.tau1_s * s * s + (1.0 + g.kc) * s + g.ki_per_s;
    EXPECT_LT(std::abs(q), 1e-9);
    EXPECT_LT(p.re[i], 0.0);
  }
}

}  // namespace
}  // namespace ema::control
