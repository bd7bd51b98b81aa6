// The microrobot plant of the seed paper (section 2), in vector form over 1 to 3 axes.
//
//   dp/dt = v
//   dv/dt = a1 w + a2 |w| w + a3 |w| w / (1 + a4 sqrt|w|) + a5 u,   w = v - v_f,  |w| its norm
//
// The paper prints w^2 and sqrt(w); the drag opposes the relative motion, so |w| w and sqrt|w| are the
// sign-consistent forms. The drag depends on the speed through the blood, the norm of the relative velocity
// vector, not on each component apart; with one axis |w| = |w_x| and the two agree (docs/physics.md
// section 1).
#pragma once

#include "control/types.hpp"

#include <cmath>

namespace ema::control {

/// Physical parameters of the robot and the blood (seed paper, Table 1).
struct PhysicalParams {
  double radius_m = 250e-6;            ///< [m] R, magnet radius
  double fluid_density_kg_m3 = 1060.0; ///< [kg/m^3] rho_f, blood
  double viscosity_pa_s = 16e-3;       ///< [Pa s] eta, blood
  double robot_density_kg_m3 = 7500.0; ///< [kg/m^3] rho_r, magnet
  double magnetization_a_m = 1.23e6;   ///< [A/m] M
};

/// Coefficients a1..a5 of the plant's velocity equation.
struct PlantCoefficients {
  double a1 = 0.0;  ///< [1/s] Stokes drag
  double a2 = 0.0;  ///< [1/m] quadratic drag
  double a3 = 0.0;  ///< [1/m] intermediate-Reynolds drag
  double a4 = 0.0;  ///< [(s/m)^0.5]
  double a5 = 0.0;  ///< [m/(s^2 T/m)] acceleration per unit gradient
};

/// a1..a5 from the physical parameters (seed paper, eq. 5).
inline PlantCoefficients coefficients(const PhysicalParams& p) {
  const double r = p.radius_m;
  PlantCoefficients c;
  c.a1 = -9.0 * p.viscosity_pa_s / (2.0 * r * r * p.robot_density_kg_m3);
  c.a2 = -0.15 * p.fluid_density_kg_m3 / (r * p.robot_density_kg_m3);
  c.a3 = -2.25 * p.fluid_density_kg_m3 / (r * p.robot_density_kg_m3);
  c.a4 = std::sqrt(2.0 * r * p.fluid_density_kg_m3 / p.viscosity_pa_s);
  c.a5 = p.magnetization_a_m / p.robot_density_kg_m3;
  return c;
}

/// [m/s^2] One component of the drag: w_mps [m/s] the component of the relative velocity, speed_mps [m/s]
/// the norm |w| of the whole vector. The scalar and the vector forms below both evaluate this one
/// expression, so with one axis (speed = |w_x|) they give the same double.
inline double drag_component(const PlantCoefficients& c, double speed_mps, double w_mps) {
  return c.a1 * w_mps + c.a2 * speed_mps * w_mps + c.a3 * speed_mps * w_mps / (1.0 + c.a4 * std::sqrt(speed_mps));
}

/// drag_component() with its denominator 1 + a4 sqrt(speed) computed once for every axis: the same double.
inline double drag_component(const PlantCoefficients& c, double speed_mps, double denominator, double w_mps) {
  return c.a1 * w_mps + c.a2 * speed_mps * w_mps + c.a3 * speed_mps * w_mps / denominator;
}

/// [m/s^2] Drag acceleration at relative velocity w [m/s] along one axis; odd in w, always opposing w.
inline double drag_accel(const PlantCoefficients& c, double w_mps) {
  return drag_component(c, std::abs(w_mps), w_mps);
}

/// [1/s] d(drag_accel)/dw, used by the estimator's linearisation and by error bounds.
inline double drag_accel_slope(const PlantCoefficients& c, double w_mps) {
  const double aw = std::abs(w_mps);
  const double s = std::sqrt(aw);
  const double den = 1.0 + c.a4 * s;
  // d/dw (|w| w) = 2|w|;  d/dw (|w| w / (1 + a4 sqrt|w|)) = 2|w|/den - a4 |w|^1.5 / (2 den^2)
  return c.a1 + 2.0 * c.a2 * aw + c.a3 * (2.0 * aw / den - 0.5 * c.a4 * aw * s / (den * den));
}

/// How the drag acts in 2 or 3 axes. With one axis the two are the same.
enum class DragModel {
  kVector,   ///< the physics: every component uses the norm |w| of the relative velocity
  kPerAxis,  ///< each component its own |w_k| w_k: the former model, kept to measure its error
};

/// [m/s] The norm of the first `axes` components of w [m/s]; exactly |w_0| with one axis (no square root
/// of a square, which would round or underflow).
inline double relative_speed_mps(const AxisVector& w_mps, int axes) {
  if (axes == 1) return std::abs(w_mps[0]);
  double sum = 0.0;
  for (int k = 0; k < axes; ++k) sum += w_mps[k] * w_mps[k];
  return std::sqrt(sum);
}

/// [m/s^2] Drag acceleration vector at the relative velocity w [m/s] over the first `axes` components
/// (the others are zero): a1 w + a2 |w| w + a3 |w| w / (1 + a4 sqrt|w|). It is the scalar factor
/// a1 + a2 |w| + a3 |w| / (1 + a4 sqrt|w|), negative for every |w|, times w: the drag points against the
/// relative velocity and its magnitude is the one-axis drag at the speed |w|, whatever the direction.
/// With one axis, or model = kPerAxis, each component is drag_accel(c, w_k).
inline AxisVector drag_accel(const PlantCoefficients& c, const AxisVector& w_mps, int axes,
                             DragModel model = DragModel::kVector) {
  AxisVector d = AxisVector::Zero();
  if (model == DragModel::kPerAxis) {
    for (int k = 0; k < axes; ++k) d[k] = drag_accel(c, w_mps[k]);
    return d;
  }
  const double speed = relative_speed_mps(w_mps, axes);
  const double denominator = 1.0 + c.a4 * std::sqrt(speed);
  for (int k = 0; k < axes; ++k) d[k] = drag_component(c, speed, denominator, w_mps[k]);
  return d;
}

/// [m/s^2] The plant's acceleration: drag at w = v - v_f plus the magnetic term a5 u.
inline double plant_accel(const PlantCoefficients& c, double velocity_mps, double flow_mps,
                          double gradient_t_per_m) {
  return drag_accel(c, velocity_mps - flow_mps) + c.a5 * gradient_t_per_m;
}

/// Position and velocity of one axis.
struct AxisState {
  double position_m = 0.0;
  double velocity_mps = 0.0;
};

/// The classical RK4 scheme of one axis over dt_s under the acceleration accel(v, flow) [m/s^2], the flow
/// sampled at the start, middle and end of the step, on a value type T: double for one axis, or an Eigen
/// array holding independent axes as lanes, each lane computed with the same operations in the same order
/// as the double (the lanes' dependency chains through sqrt and division then overlap).
template <class T, class Accel>
inline void rk4_scheme(const T& position, const T& velocity, const T& flow_start_mps, const T& flow_mid_mps,
                       const T& flow_end_mps, double dt_s, const Accel& accel, T& position_out, T& velocity_out) {
  const T v1 = velocity;
  const T k1 = accel(v1, flow_start_mps);
  const T v2 = v1 + 0.5 * dt_s * k1;
  const T k2 = accel(v2, flow_mid_mps);
  const T v3 = v1 + 0.5 * dt_s * k2;
  const T k3 = accel(v3, flow_mid_mps);
  const T v4 = v1 + dt_s * k3;
  const T k4 = accel(v4, flow_end_mps);
  position_out = position + dt_s / 6.0 * (v1 + 2.0 * v2 + 2.0 * v3 + v4);
  velocity_out = v1 + dt_s / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

/// One classical RK4 step of one axis over dt_s under the acceleration accel(v, flow) [m/s^2], the flow
/// sampled at the start, middle and end of the step.
template <class Accel>
inline AxisState rk4_axis_step(const AxisState& s, double flow_start_mps, double flow_mid_mps,
                               double flow_end_mps, double dt_s, const Accel& accel) {
  AxisState out;
  rk4_scheme(s.position_m, s.velocity_mps, flow_start_mps, flow_mid_mps, flow_end_mps, dt_s, accel,
             out.position_m, out.velocity_mps);
  return out;
}

/// One classical RK4 step of one axis over dt_s with the gradient held constant (zero-order hold) and
/// the flow sampled at the start, middle and end of the step.
inline AxisState rk4_step(const PlantCoefficients& c, const AxisState& s, double gradient_t_per_m,
                          double flow_start_mps, double flow_mid_mps, double flow_end_mps,
                          double dt_s) {
  return rk4_axis_step(s, flow_start_mps, flow_mid_mps, flow_end_mps, dt_s,
                       [&](double v, double flow) { return plant_accel(c, v, flow, gradient_t_per_m); });
}

/// [m/s^2] The plant's acceleration vector over `axes` axes: drag at w = v - v_f plus a5 u.
inline AxisVector plant_accel(const PlantCoefficients& c, const AxisVector& velocity_mps, const AxisVector& flow_mps,
                              const AxisVector& gradient_tpm, int axes, DragModel model = DragModel::kVector) {
  AxisVector a = drag_accel(c, velocity_mps - flow_mps, axes, model);
  for (int k = 0; k < axes; ++k) a[k] += c.a5 * gradient_tpm[k];
  return a;
}

/// Position and velocity of every axis (entries beyond the configured axes stay zero).
struct PlantState {
  AxisVector position_m = AxisVector::Zero();
  AxisVector velocity_mps = AxisVector::Zero();
};

/// One classical RK4 step of the vector plant over dt_s, as rk4_step() does for one axis: the gradient
/// held, the flow sampled at the start, middle and end of the step. With one axis, or model = kPerAxis
/// (where the axes do not couple), it is rk4_step() on each axis, the same code; in vector form each
/// component goes through the operations of rk4_step() in the same order, with the drag's |w| taken over
/// every axis at each stage (and the drag's denominator once per stage).
inline PlantState rk4_step(const PlantCoefficients& c, const PlantState& s, const AxisVector& gradient_tpm,
                           const AxisVector& flow_start_mps, const AxisVector& flow_mid_mps,
                           const AxisVector& flow_end_mps, double dt_s, int axes,
                           DragModel model = DragModel::kVector) {
  PlantState out = s;
  if (axes == 1 || model == DragModel::kPerAxis) {
    for (int k = 0; k < axes; ++k) {
      const AxisState a = rk4_step(c, AxisState{s.position_m[k], s.velocity_mps[k]}, gradient_tpm[k],
                                   flow_start_mps[k], flow_mid_mps[k], flow_end_mps[k], dt_s);
      out.position_m[k] = a.position_m;
      out.velocity_mps[k] = a.velocity_mps;
    }
    return out;
  }
  // The acceleration of every axis at velocity v against flow f: drag_component() with the shared |w|.
  const auto accel = [&](const double* v, const AxisVector& f, double* a) {
    double w[kMaxAxes] = {};
    double sum = 0.0;
    for (int k = 0; k < axes; ++k) {
      w[k] = v[k] - f[k];
      sum += w[k] * w[k];
    }
    const double speed = std::sqrt(sum), denominator = 1.0 + c.a4 * std::sqrt(speed);
    for (int k = 0; k < axes; ++k) a[k] = drag_component(c, speed, denominator, w[k]) + c.a5 * gradient_tpm[k];
  };
  double v1[kMaxAxes] = {}, v2[kMaxAxes] = {}, v3[kMaxAxes] = {}, v4[kMaxAxes] = {};
  double k1[kMaxAxes] = {}, k2[kMaxAxes] = {}, k3[kMaxAxes] = {}, k4[kMaxAxes] = {};
  for (int k = 0; k < axes; ++k) v1[k] = s.velocity_mps[k];
  accel(v1, flow_start_mps, k1);
  for (int k = 0; k < axes; ++k) v2[k] = v1[k] + 0.5 * dt_s * k1[k];
  accel(v2, flow_mid_mps, k2);
  for (int k = 0; k < axes; ++k) v3[k] = v1[k] + 0.5 * dt_s * k2[k];
  accel(v3, flow_mid_mps, k3);
  for (int k = 0; k < axes; ++k) v4[k] = v1[k] + dt_s * k3[k];
  accel(v4, flow_end_mps, k4);
  for (int k = 0; k < axes; ++k) {
    out.position_m[k] = s.position_m[k] + dt_s / 6.0 * (v1[k] + 2.0 * v2[k] + 2.0 * v3[k] + v4[k]);
    out.velocity_mps[k] = v1[k] + dt_s / 6.0 * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k]);
  }
  return out;
}

}  // namespace ema::control
