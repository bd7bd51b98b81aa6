// Tuning of the GLC's outer PI with bias (seed paper eqs. 24-28) and its stability check.
#pragma once

#include <string>

namespace ema::control {

/// How the integral gain follows from the IMC parameters.
enum class IntegralRule {
  /// Ki = Kc / (g1 + g2) = 1 / tau: the standard IMC result, stable for every positive g1, g2, tau.
  kImc,
  /// The seed paper's eq. 28 read literally: Ki = 1 / (g1 g2). Kept for reproduction; often unstable.
  kPaperLiteral,
};

/// Internal-model-control design parameters.
struct ImcTuning {
  double g1_s = 0.05;   ///< [s] first time constant of the linearised loop
  double g2_s = 0.05;   ///< [s] second time constant
  double tau_s = 0.1;   ///< [s] closed-loop time constant of the outer PI
  IntegralRule rule = IntegralRule::kImc;
};

/// Gains the law runs with.
struct GlcGains {
  double tau1_s = 0.0;        ///< [s] tau1 = g1 + g2
  double tau2_s2 = 0.0;       ///< [s^2] tau2 = g1 g2
  double kc = 0.0;            ///< [1] proportional gain (g1 + g2) / tau
  double ki_per_s = 0.0;      ///< [1/s] integral gain
};

/// Gains from IMC parameters. Inputs must be positive; see check_tuning().
GlcGains derive_gains(const ImcTuning& t);

/// Result of the Routh-Hurwitz test on the error dynamics
/// tau2 e''' + tau1 e'' + (1 + Kc) e' + Ki e = 0.
struct StabilityReport {
  bool stable = false;
  double lhs = 0.0;  ///< tau1 (1 + Kc)
  double rhs = 0.0;  ///< tau2 Ki; stability needs lhs > rhs and every coefficient positive
  std::string message;  ///< names the numbers when unstable
};

/// Routh-Hurwitz on the third-order error dynamics.
StabilityReport check_stability(const GlcGains& g);

/// Roots of tau2 s^3 + tau1 s^2 + (1 + Kc) s + Ki, for reporting closed-loop poles [1/s].
struct ClosedLoopPoles {
  double re[3] = {0, 0, 0};
  double im[3] = {0, 0, 0};
};
ClosedLoopPoles closed_loop_poles(const GlcGains& g);

}  // namespace ema::control
