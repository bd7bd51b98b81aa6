// A PID on position WITHOUT linearization: the baseline the GLC is compared against (docs/comparison.md).
//
// Design, on the plant linearised at rest (plant.hpp, w = v - v_f small: the a2 and a3 terms are
// O(w^2) and drop out):
//
//   v' = a1 (v - v_f) + a5 u   =>   Y(s)/U(s) = a5 / (s (s - a1)) = K / (s (T s + 1)),
//   K = a5 / (-a1) = 1.068 (m/s)/(T/m),   T = -1/a1 = 6.51 ms      (Table 1: a1 = -153.6 1/s, a5 = 164).
//
// The flow enters as the acceleration disturbance -a1 v_f; the PID knows nothing of it (no model, no
// flow estimate, no drag cancellation): the integral and the feedback bandwidth alone must reject it.
//
// Tuning: the SIMC/IMC rule for an integrator with a lag (Skogestad 2003), series form
//   C(s) = Kc (1 + 1/(Ti s)) (1 + Td s),   Kc = 1/(K tau_c),  Ti = 4 tau_c,  Td = T.
// The derivative zero cancels the drag pole, so the loop is L = (4 tau_c s + 1)/(4 tau_c^2 s^2) and the
// complementary sensitivity T_pid(s) = (4 tau_c s + 1)/(2 tau_c s + 1)^2: a double pole at -1/(2 tau_c).
// With x = w tau_c, |T_pid(jw)|^2 = (1 + 16 x^2)/(1 + 4 x^2)^2, which equals 1/2 where
// 16 x^4 - 24 x^2 - 1 = 0, i.e. x^2 = (3 + sqrt(10))/4, x = 1.2412. So the -3 dB bandwidth is
// w_b = 1.2412 / tau_c, and tau_c follows from the bandwidth to match.
//
// Same closed-loop bandwidth as the GLC: with exact linearization the GLC's loop is
// tau2 y'' + tau1 y' + y = v, v = ... + Kc e + Ki int(e), so its complementary sensitivity is
//   T_glc(s) = (tau1 s^2 + (1 + Kc) s + Ki) / (tau2 s^3 + tau1 s^2 + (1 + Kc) s + Ki),
// whose denominator has the GLC's closed-loop poles. With the shipped tuning (g1 = g2 = 0.05 s,
// tau = 0.1 s: tau1 = 0.1 s, tau2 = 0.0025 s^2, Kc = 1, Ki = 10 1/s) the poles are -7.04 and
// -16.48 +/- 17.21j rad/s, |T_glc| peaks at 1.39 and falls through 1/sqrt(2) at w_b = 57.4 rad/s.
// Then tau_c = 1.2412 / 57.4 = 21.6 ms, and in parallel form (u = Kp e + Ki int(e) + Kd e'):
//   Kp = Kc (1 + Td/Ti) = 46.6 T/m per m,   Ki = Kc / Ti = 501 T/m per m s,   Kd = Kc Td = 0.282 T/m per m/s,
// with closed-loop poles -23.1 (double) and -153.6 rad/s (the cancelled drag pole).
//
// Derivative: on the error rate e' = y_d' - v^, with v^ the estimator's velocity. y_d' comes from the
// C^2 reference shaper, so there is no derivative kick; and v^ (the EKF's, latency compensated) is far
// cleaner than a difference of positions: differencing a 30-100 Hz tracker with 10-50 um noise gives a
// velocity noise of about sigma sqrt(2) f = 0.4-7 mm/s, as large as the 2 mm/s reference speed itself.
//
// Anti-windup: the same conditional integration as the GLC (glc.hpp): the integral enters u with the
// positive gain Ki, so an axis the cap clipped does not integrate error of the clipped sign; a
// non-finite error is discarded.
//
// Calling context: the methods below run on the loop's real-time thread, once per cycle unless their
// comment says otherwise, and never block or allocate; constructors and reset() run at start-up.
#pragma once

#include "control/glc.hpp"
#include "control/conditional_integrator.hpp"
#include "control/gradient_cap.hpp"
#include "control/plant.hpp"
#include "control/state_estimator.hpp"
#include "control/tuning.hpp"
#include "control/types.hpp"

#include <cmath>
#include <complex>
#include <optional>

namespace ema::control {

/// Gains of the PID baseline (parallel form) and the design figures they came from.
struct PidGains {
  double kp_tpm_per_m = 0.0;      ///< [T/m per m] proportional
  double ki_tpm_per_m_s = 0.0;    ///< [T/m per m s] integral
  double kd_tpm_per_mps = 0.0;    ///< [T/m per m/s] derivative, on y_d' - v^
  double tau_c_s = 0.0;           ///< [s] SIMC closed-loop time constant
  double bandwidth_rad_s = 0.0;   ///< [rad/s] -3 dB bandwidth of the complementary sensitivity
};

/// x = w_b tau_c at the -3 dB point of (4 x j + 1)/(2 x j + 1)^2: x^2 = (3 + sqrt(10))/4.
inline double simc_bandwidth_factor() { return std::sqrt((3.0 + std::sqrt(10.0)) / 4.0); }

namespace detail {

/// First frequency [rad/s] at which |t(w)| falls below 1/sqrt(2), for a t with t(0) = 1; scans up in
/// 1 % steps from 1e-3 rad/s, then bisects. 0 if it never falls within 1e6 rad/s. Start-up only.
template <typename F>
double minus_3db_rad_s(F t) {
  const double level = 1.0 / std::sqrt(2.0);
  double lo = 1e-3;
  for (double hi = lo * 1.01; hi < 1e6; lo = hi, hi *= 1.01) {
    if (std::abs(t(hi)) >= level) continue;
    for (int i = 0; i < 100; ++i) {
      const double mid = 0.5 * (lo + hi);
      (std::abs(t(mid)) >= level ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
  return 0.0;
}

}  // namespace detail

/// [rad/s] -3 dB bandwidth of the GLC's complementary sensitivity T_glc (see the file comment).
inline double glc_bandwidth_rad_s(const GlcGains& g) {
  return detail::minus_3db_rad_s([&g](double w) {
    const std::complex<double> s(0.0, w);
    const std::complex<double> num = g.tau1_s * s * s + (1.0 + g.kc) * s + g.ki_per_s;
    return num / (g.tau2_s2 * s * s * s + num);
  });
}

/// [rad/s] -3 dB bandwidth of the PID's complementary sensitivity on the plant linearised at rest,
/// a5 (Kd s^2 + Kp s + Ki) / (s^2 (s - a1) + a5 (Kd s^2 + Kp s + Ki)). For checking a design.
inline double pid_bandwidth_rad_s(const PlantCoefficients& p, const PidGains& g) {
  return detail::minus_3db_rad_s([&p, &g](double w) {
    const std::complex<double> s(0.0, w);
    const std::complex<double> num =
        p.a5 * (g.kd_tpm_per_mps * s * s + g.kp_tpm_per_m * s + g.ki_tpm_per_m_s);
    return num / (s * s * (s - p.a1) + num);
  });
}

/// PID gains for the same closed-loop bandwidth as the GLC with gains glc, on the plant p linearised at
/// rest (file comment). nullopt when the plant has no drag (a1 >= 0), no authority (a5 <= 0) or the
/// GLC's bandwidth cannot be found (an unstable or degenerate tuning). Start-up only.
inline std::optional<PidGains> derive_pid_gains(const PlantCoefficients& p, const GlcGains& glc) {
  if (!(p.a1 < 0.0) || !(p.a5 > 0.0)) return std::nullopt;
  const double wb = glc_bandwidth_rad_s(glc);
  if (!(wb > 0.0)) return std::nullopt;
  const double k = p.a5 / (-p.a1);  // [(m/s)/(T/m)] integrator gain below the drag pole
  const double lag_s = -1.0 / p.a1;  // [s] drag time constant
  PidGains g;
  g.bandwidth_rad_s = wb;
  g.tau_c_s = simc_bandwidth_factor() / wb;
  const double kc = 1.0 / (k * g.tau_c_s);
  const double ti_s = 4.0 * g.tau_c_s;
  // Series (1 + 1/(Ti s))(1 + Td s) = (1 + Td/Ti) + 1/(Ti s) + Td s.
  g.kp_tpm_per_m = kc * (1.0 + lag_s / ti_s);
  g.ki_tpm_per_m_s = kc / ti_s;
  g.kd_tpm_per_mps = kc * lag_s;
  return g;
}

/// The PID baseline, per axis. It fills the same LawStep record as the GLC so that the loop and the
/// telemetry see one shape whatever the law (outer_v_m, meaningless here, stays 0).
class PidBaseline {
 public:
  PidBaseline(const PidGains& gains, int axes, bool anti_windup)
      : gains_(gains), axes_(axes), integral_(axes, anti_windup) {}

  /// Forgets the integral (bumpless start from a fresh reference).
  void reset() { integral_.reset(); }

  /// The request for this cycle, from the estimator's position and velocity (never its flow).
  LawStep compute(const Reference& ref, const StateEstimate& est) const {
    LawStep s;
    for (int k = 0; k < axes_; ++k) {
      const double e = ref.position_m[k] - est.position_m[k];
      const double e_rate = ref.velocity_mps[k] - est.velocity_mps[k];
      s.error_m[k] = e;
      s.request_tpm[k] = gains_.kp_tpm_per_m * e + gains_.ki_tpm_per_m_s * integral_.value()[k] +
                         gains_.kd_tpm_per_mps * e_rate;
    }
    return s;
  }

  /// Integrates this cycle's error over dt_s after the cap has acted; with anti-windup on, an axis the
  /// cap clipped does not integrate in the clipped direction, and nothing integrates on a non-finite
  /// request. A non-finite error is always discarded.
  void commit(const LawStep& step, const CapResult& cap, double dt_s) {
    integral_.integrate(step.error_m, cap, dt_s);
  }

  const AxisVector& integral_m_s() const { return integral_.value(); }
  const PidGains& gains() const { return gains_; }

 private:
  PidGains gains_;
  int axes_;
  ConditionalIntegrator integral_;  ///< [m s] integral of e, with anti-windup
};

}  // namespace ema::control
