// The globally linearizing control law (seed paper section 3) with its outer PI with bias.
//
// Inner loop (eq. 17): u makes tau2 y'' + tau1 y' + y = v exact,
//   u = [v - y - tau1 x2^ - tau2 (a1 w^ + a2 |w^| w^ + a3 |w^| w^ / (1 + a4 sqrt|w^|))] / (tau2 a5),
//   w^ = x2^ - v_f^.
//
// In 2 or 3 axes the drag is the vector D(w) = (a1 + a2 |w| + a3 |w| / (1 + a4 sqrt|w|)) w with |w| the
// norm (control/plant.hpp), so each axis's drag depends on every axis's relative velocity. The law per
// axis is still exact feedback linearization: the plant is
//   y_k'' = D_k(w) + a5 u_k,   k = 0 .. axes - 1,
// with the input entering each axis alone and with the same gain a5 (the input matrix a5 I is invertible),
// and D_k(w) a known function of the state (x2, v_f), however it couples the axes. Substituting
//   u_k = [v_k - y_k - tau1 x2_k - tau2 D_k(w)] / (tau2 a5)
// gives tau2 y_k'' = tau2 D_k(w) + v_k - y_k - tau1 x2_k - tau2 D_k(w), i.e.
//   tau2 y_k'' + tau1 y_k' + y_k = v_k
// on every axis, with the coupling cancelled exactly: the same form as the one-axis law, with D_k taken
// from the whole vector w^ (evaluating it per axis, |w_k| w_k, would leave the residual
// tau2 (D_k(w) - D_k^per-axis(w_k)) in each axis's equation).
// Outer loop (eq. 22): v = tau2 y_d'' + tau1 y_d' + y_d + Kc e + Ki integral(e),  e = y_d - y.
//
// Calling context: the methods below run on the loop's real-time thread, once per cycle unless their
// comment says otherwise, and never block or allocate; constructors and reset() run at start-up.
#pragma once

#include "control/conditional_integrator.hpp"
#include "control/gradient_cap.hpp"
#include "control/plant.hpp"
#include "control/state_estimator.hpp"
#include "control/tuning.hpp"
#include "control/types.hpp"

namespace ema::control {

/// What the law computed in one cycle, before the cap.
struct LawStep {
  AxisVector request_tpm = AxisVector::Zero();  ///< [T/m] u before the cap
  AxisVector error_m = AxisVector::Zero();      ///< [m] e = y_d - y
  AxisVector outer_v_m = AxisVector::Zero();    ///< [m] v of the outer loop
};

/// GLC with PI and bias, per axis, with anti-windup driven by the cap.
class GlcController {
 public:
  /// drag: the drag the law cancels; the vector form is the physics, kPerAxis only reproduces the former
  /// law for the drag study (tools/drag_study).
  GlcController(const PlantCoefficients& plant, const GlcGains& gains, int axes, bool anti_windup,
                DragModel drag = DragModel::kVector)
      : plant_(plant), gains_(gains), axes_(axes), drag_(drag), integral_(axes, anti_windup) {}

  /// Forgets the integral (bumpless start from a fresh reference).
  void reset() { integral_.reset(); }

  /// The request for this cycle. y_m is the position the law acts on (the estimator's, at this cycle's
  /// time).
  LawStep compute(const Reference& ref, const StateEstimate& est) const {
    LawStep s;
    const double tau1 = gains_.tau1_s;
    const double tau2 = gains_.tau2_s2;
    AxisVector w = AxisVector::Zero();
    for (int k = 0; k < axes_; ++k) w[k] = est.velocity_mps[k] - est.flow_mps[k];
    const AxisVector drag = drag_accel(plant_, w, axes_, drag_);
    for (int k = 0; k < axes_; ++k) {
      const double y = est.position_m[k];
      const double x2 = est.velocity_mps[k];
      const double e = ref.position_m[k] - y;
      const double v = tau2 * ref.accel_mps2[k] + tau1 * ref.velocity_mps[k] + ref.position_m[k] +
                       gains_.kc * e + gains_.ki_per_s * integral_.value()[k];
      s.error_m[k] = e;
      s.outer_v_m[k] = v;
      s.request_tpm[k] = (v - y - tau1 * x2 - tau2 * drag[k]) / (tau2 * plant_.a5);
    }
    return s;
  }

  /// Integrates this cycle's error over dt_s after the cap has acted. With anti-windup on, an axis that
  /// the cap clipped does not integrate in the clipped direction; a non-finite error is discarded.
  void commit(const LawStep& step, const CapResult& cap, double dt_s) {
    integral_.integrate(step.error_m, cap, dt_s);
  }

  const AxisVector& integral_m_s() const { return integral_.value(); }
  const GlcGains& gains() const { return gains_; }

 private:
  PlantCoefficients plant_;
  GlcGains gains_;
  int axes_;
  DragModel drag_;
  ConditionalIntegrator integral_;  ///< [m s] integral of e, with anti-windup
};

}  // namespace ema::control
