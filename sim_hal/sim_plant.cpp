#include "sim_hal/sim_plant.hpp"

#include <algorithm>
#include <cmath>

namespace ema::sim {

SimPlant::SimPlant(const SimPlantConfig& c) : c_(c) {
  for (int k = 0; k < c_.axes; ++k) state_.position_m[k] = c_.initial_position_m[k];
  setpoint_a_ = control::CoilVector::Zero(c_.actuation.cols());
  current_a_ = setpoint_a_;
}

control::AxisVector SimPlant::flow_at(double t_s) const {
  control::AxisVector f = control::AxisVector::Zero();
  f[c_.flow_axis] = c_.flow.velocity_mps(t_s);
  return f;
}

control::AxisVector SimPlant::position_m() const { return state_.position_m; }

control::AxisVector SimPlant::velocity_mps() const { return state_.velocity_mps; }

control::AxisVector SimPlant::gradient_tpm() const {
  control::AxisVector g = control::AxisVector::Zero();
  g.head(c_.actuation.rows()).noalias() = c_.actuation * current_a_;
  return g;
}

void SimPlant::substep(double dt_s, const control::AxisVector& u) {
  const double t0 = control::to_seconds(t_ns_);
  const control::AxisVector f0 = t0 == end_t_s_ ? end_flow_mps_ : flow_at(t0);
  const control::AxisVector fm = flow_at(t0 + 0.5 * dt_s);
  end_t_s_ = t0 + dt_s;
  end_flow_mps_ = flow_at(end_t_s_);
  const control::AxisVector& f1 = end_flow_mps_;
  if (c_.axes == 1 || c_.drag == control::DragModel::kPerAxis) {
    // Uncoupled axes: the one-axis step on each, inline (what the vector step does then, without its call).
    for (int k = 0; k < c_.axes; ++k) {
      const control::AxisState s = control::rk4_step(
          c_.plant, control::AxisState{state_.position_m[k], state_.velocity_mps[k]}, u[k], f0[k], fm[k], f1[k], dt_s);
      state_.position_m[k] = s.position_m;
      state_.velocity_mps[k] = s.velocity_mps;
    }
    return;
  }
  // The drag couples the axes through |w|: one step of the whole vector (the state beyond c_.axes stays
  // zero: no gradient, no flow and no drag act there).
  state_ = control::rk4_step(c_.plant, state_, u, f0, fm, f1, dt_s, c_.axes, c_.drag);
}

void SimPlant::advance_to(std::int64_t t_ns) {
  // Ideal coils follow their setpoints at once: the currents, and so the gradient, are the same over
  // every substep until the next set_current_setpoints(). Coils with an L/R hold each substep's current
  // over it, so their substep is at most a tenth of L/R, whatever substep_s asks (docs/physics.md).
  const bool ideal = !(c_.coil_time_constant_s > 0.0);
  const double step_s = ideal ? c_.substep_s : std::min(c_.substep_s, 0.1 * c_.coil_time_constant_s);
  const auto step_ns = std::max<std::int64_t>(1, std::llround(step_s * control::kNsPerS));
  control::AxisVector held_u = control::AxisVector::Zero();
  if (ideal && t_ns_ < t_ns) {
    current_a_ = setpoint_a_;
    held_u = gradient_tpm();
  }
  while (t_ns_ < t_ns) {
    const std::int64_t dt_ns = std::min(step_ns, t_ns - t_ns_);
    const double dt_s = control::to_seconds(dt_ns);
    if (ideal) {
      substep(dt_s, held_u);
    } else {
      // Coil currents: exact first-order step toward the setpoint.
      const double k = 1.0 - std::exp(-dt_s / c_.coil_time_constant_s);
      current_a_ += k * (setpoint_a_ - current_a_);
      substep(dt_s, gradient_tpm());
    }
    t_ns_ += dt_ns;
  }
}

}  // namespace ema::sim
