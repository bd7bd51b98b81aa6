// What the gradient cap and the coils' current limits let the actuator do (docs/physics.md sections 4
// and 5).
#pragma once

#include "control/allocation.hpp"
#include "control/plant.hpp"
#include "control/types.hpp"

#include <array>

namespace ema::control {

/// [m/s] Largest steady speed of the robot relative to the blood at gradient cap_tpm: the w > 0 where
/// drag_accel(w) + a5 cap = 0. Drag is odd and strictly decreasing, so bisection finds the unique root.
/// The same in every direction: the vector drag at w = s d (|d| = 1) is drag_accel(s) d, whose magnitude
/// is that of the one-axis drag at the speed s (control/plant.hpp), and the cap bounds |u|.
double max_relative_speed_mps(const PlantCoefficients& c, double cap_tpm);

/// [T/m] Gradient that holds the acceleration y_d'' at velocity y_d' against flow v_f on one axis,
/// from the plant equation: a5 u = y_d'' - drag(y_d' - v_f).
inline double feedforward_gradient_tpm(const PlantCoefficients& c, double yd_dot_mps,
                                       double yd_ddot_mps2, double flow_mps) {
  return (yd_ddot_mps2 - drag_accel(c, yd_dot_mps - flow_mps)) / c.a5;
}

/// [T/m] The same over `axes` axes with the vector drag: a5 u = y_d'' - D(y_d' - v_f), D coupling the axes
/// through |y_d' - v_f| (control/plant.hpp). With one axis each entry is feedforward_gradient_tpm().
inline AxisVector feedforward_gradient_tpm(const PlantCoefficients& c, const AxisVector& yd_dot_mps,
                                           const AxisVector& yd_ddot_mps2, const AxisVector& flow_mps, int axes,
                                           DragModel drag = DragModel::kVector) {
  const AxisVector d = drag_accel(c, yd_dot_mps - flow_mps, axes, drag);
  AxisVector u = AxisVector::Zero();
  for (int k = 0; k < axes; ++k) u[k] = (yd_ddot_mps2[k] - d[k]) / c.a5;
  return u;
}

// Reachable gradient: how large a gradient the loop can really deliver in a direction.
//
// The loop turns a request g into currents in three steps: the magnitude cap (|g| <= cap, direction
// kept; control/gradient_cap.hpp), i = A+ g, and a uniform scale-down when any |i_j| exceeds its limit
// L_j (control/allocation.hpp). Each step only ever reduces the request and keeps its direction, so
// along a unit direction d the delivered gradient is s d for the largest s the three steps let through:
//
//   g = s d, s >= 0  =>  i = A+ (s d) = s (A+ d) = s p,  p = A+ d  (linearity of A+)
//   coil j within its limit:  s |p_j| <= L_j  <=>  s <= L_j / |p_j|   (no bound where p_j = 0)
//   the cap:                  |s d| = s <= cap                         (|d| = 1)
//   =>  s_max(d) = min( cap, min_{j: p_j != 0} L_j / |p_j| ).
//
// At s_max the coil j* that attains the minimum sits exactly at its limit (or the gradient at the cap),
// and any larger s is scaled back to it: s_max is where a limit starts to reduce, never beyond.
//
// Opposite directions reach the same: A+ (-d) = -p has the same |p_j|, the limits are symmetric
// (|i_j| <= L_j) and so is the cap, hence s_max(-d) = s_max(d). Both are reported all the same, so a
// printout need not rely on that argument.
//
// Along axis k (d = e_k), p is column k of A+, so s_max(+-e_k) = min(cap, min_j L_j / |(A+)_jk|).
//
// Over every unit direction d (not only the axes): the worst is
//   min_d s_max(d) = min( cap, min_j L_j / max_{|d|=1} |P_j . d| ) = min( cap, min_j L_j / ||P_j|| ),
// with P_j row j of A+, since max over unit d of |P_j . d| is ||P_j|| (Cauchy-Schwarz, attained at
// d = P_j / ||P_j||). A diagonal direction can therefore reach less than every axis does.

/// The reach along one direction.
struct DirectionReach {
  double gradient_tpm = 0.0;  ///< [T/m] largest |g| delivered unreduced: min(cap, min_j L_j / |(A+ d)_j|)
  int binding_coil = -1;      ///< the coil whose current limit sets it (the first, on a tie); -1: the cap does
  bool current_limited() const { return binding_coil >= 0; }
};

/// The reach along both directions of one axis.
struct AxisReach {
  DirectionReach positive;  ///< along +e_k
  DirectionReach negative;  ///< along -e_k (equal to positive; see the derivation above)
};

/// The reach of a configuration along its axes, and the worst of them.
struct GradientReach {
  int axes = 0;
  std::array<AxisReach, kMaxAxes> axis{};  ///< [k] for k < axes; entries beyond stay zero
  DirectionReach worst;       ///< the smallest over the 2 x axes axis directions: the effective cap along the axes
  int worst_axis = 0;         ///< the axis where worst is found (the first, on a tie)
  int worst_sign = 1;         ///< +1 or -1: which direction of worst_axis
  /// [T/m] the smallest over every unit direction, diagonals included: min(cap, min_j L_j / ||row j of A+||).
  /// At most worst.gradient_tpm; equal to it with one axis.
  double any_direction_tpm = 0.0;
};

/// Reach along the unit vector direction (in axis space; entries beyond the allocator's axes ignored),
/// through the allocator the loop uses and the cap cap_tpm. Start-up only.
DirectionReach reachable_along(const Allocator& alloc, double cap_tpm, const AxisVector& direction);

/// Reach along +-e_k for every axis of a (axes x coils [T/m/A], which must have passed
/// Allocator::validate with limits_a [A]) at the cap cap_tpm [T/m], and the worst of them. Builds the
/// same Allocator the loop builds. Start-up only: may allocate.
GradientReach reachable_gradient(const ActuationMatrix& a, const CoilVector& limits_a, double cap_tpm);

}  // namespace ema::control
