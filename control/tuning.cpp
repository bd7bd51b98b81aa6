#include "control/tuning.hpp"

#include <Eigen/Eigenvalues>

#include <cstdio>

namespace ema::control {

GlcGains derive_gains(const ImcTuning& t) {
  GlcGains g;
  g.tau1_s = t.g1_s + t.g2_s;   // eq. 24
  g.tau2_s2 = t.g1_s * t.g2_s;  // eq. 25
  g.kc = (t.g1_s + t.g2_s) / t.tau_s;  // eq. 27
  g.ki_per_s = (t.rule == IntegralRule::kImc) ? g.kc / (t.g1_s + t.g2_s)  // = 1 / tau
                                               : 1.0 / (t.g1_s * t.g2_s);  // eq. 28 as printed
  return g;
}

StabilityReport check_stability(const GlcGains& g) {
  StabilityReport r;
  r.lhs = g.tau1_s * (1.0 + g.kc);
  r.rhs = g.tau2_s2 * g.ki_per_s;
  const bool positive = g.tau2_s2 > 0.0 && g.tau1_s > 0.0 && (1.0 + g.kc) > 0.0 && g.ki_per_s >= 0.0;
  r.stable = positive && r.lhs > r.rhs;
  if (!r.stable) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "closed loop unstable (Routh-Hurwitz on tau2 e''' + tau1 e'' + (1 + Kc) e' + Ki e = 0): "
                  "tau1 (1 + Kc) = %.6g must exceed tau2 Ki = %.6g "
                  "(tau1 = %.6g s, tau2 = %.6g s^2, Kc = %.6g, Ki = %.6g 1/s)",
                  r.lhs, r.rhs, g.tau1_s, g.tau2_s2, g.kc, g.ki_per_s);
    r.message = buf;
  }
  return r;
}

ClosedLoopPoles closed_loop_poles(const GlcGains& g) {
  // Companion matrix of s^3 + (tau1/tau2) s^2 + ((1 + Kc)/tau2) s + Ki/tau2.
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  c(0, 0) = -g.tau1_s / g.tau2_s2;
  c(0, 1) = -(1.0 + g.kc) / g.tau2_s2;
  c(0, 2) = -g.ki_per_s / g.tau2_s2;
  c(1, 0) = 1.0;
  c(2, 1) = 1.0;
  const Eigen::Vector3cd ev = c.eigenvalues();
  ClosedLoopPoles p;
  for (int i = 0; i < 3; ++i) {
    p.re[i] = ev[i].real();
    p.im[i] = ev[i].imag();
  }
  return p;
}

}  // namespace ema::control
