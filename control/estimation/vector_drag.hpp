// The drag of the vector plant (docs/physics.md section 1) as one axis's filter sees it: the drag on
// axis a is w_a g(|w|), g(r) = a1 + a2 r + a3 r / (1 + a4 sqrt(r)), with |w| the norm of the relative
// velocity over every axis. The per-axis filter holds the other axes' relative velocities at their
// values at the start of the step (from the previous estimate): their squared sum is `others_m2s2`.
// With others_m2s2 = 0 (one axis, or the others at rest in the blood) these are plant.hpp's functions
// themselves, so the one-axis filter is unchanged bit for bit.
#pragma once

#include "control/plant.hpp"

#include <cmath>

namespace ema::control::estimation {

/// [m/s^2] Drag on one axis at relative velocity w_mps with the others' squared relative speed held.
inline double vector_drag_accel(const PlantCoefficients& c, double w_mps, double others_m2s2) {
  if (others_m2s2 == 0.0) return drag_accel(c, w_mps);
  return drag_component(c, std::sqrt(w_mps * w_mps + others_m2s2), w_mps);  // the plant's own expression
}

/// [1/s] d(vector_drag_accel)/dw_a: g(r) + g'(r) w_a^2 / r, g'(r) = a2 + a3 (1 + a4 sqrt(r) / 2) / den^2,
/// den = 1 + a4 sqrt(r) (with others_m2s2 = 0 it is plant.hpp's drag_accel_slope).
inline double vector_drag_slope(const PlantCoefficients& c, double w_mps, double others_m2s2) {
  if (others_m2s2 == 0.0) return drag_accel_slope(c, w_mps);
  const double r = std::sqrt(w_mps * w_mps + others_m2s2);
  const double s = std::sqrt(r);
  const double den = 1.0 + c.a4 * s;
  const double g = c.a1 + c.a2 * r + c.a3 * r / den;
  const double dg = c.a2 + c.a3 * (1.0 + 0.5 * c.a4 * s) / (den * den);
  return g + dg * w_mps * w_mps / r;
}

}  // namespace ema::control::estimation
