// What the gradient cap lets the actuator do (docs/physics.md section 4).
#pragma once

#include "control/plant.hpp"
#include "control/types.hpp"

namespace ema::control {

/// [m/s] Largest steady speed of the robot relative to the blood at gradient cap_tpm: the w > 0 where
/// drag_accel(w) + a5 cap = 0. Drag is odd and strictly decreasing, so bisection finds the unique root.
double max_relative_speed_mps(const PlantCoefficients& c, double cap_tpm);

/// [T/m] Gradient that holds the acceleration y_d'' at velocity y_d' against flow v_f on one axis,
/// from the plant equation: a5 u = y_d'' - drag(y_d' - v_f).
inline double feedforward_gradient_tpm(const PlantCoefficients& c, double yd_dot_mps,
                                       double yd_ddot_mps2, double flow_mps) {
  return (yd_ddot_mps2 - drag_accel(c, yd_dot_mps - flow_mps)) / c.a5;
}

}  // namespace ema::control
