// The physical bench in simulation: coil currents -> gradient (true actuation matrix) -> microrobot plant
// (the vector drag of control/plant.hpp, all axes together), integrated with RK4 at a sub-step of the loop
// period, in blood flowing along one axis.
#pragma once

#include "control/flow.hpp"
#include "control/plant.hpp"
#include "control/types.hpp"

#include <cstdint>

namespace ema::sim {

struct SimPlantConfig {
  control::PlantCoefficients plant;
  int axes = 1;
  control::FlowProfile flow;
  int flow_axis = 0;                    ///< the vessel axis: flow acts along this axis only
  control::ActuationMatrix actuation;   ///< [T/m/A] the bench's true gradient per ampere
  double coil_time_constant_s = 0.0;    ///< [s] L/R of the coils' current loop; 0 = ideal
  double substep_s = 1e-4;              ///< [s] RK4 step
  control::AxisVector initial_position_m = control::AxisVector::Zero();
  /// the drag's physics; kPerAxis (the former model) only to measure what it changes (docs/physics.md)
  control::DragModel drag = control::DragModel::kVector;
};

class SimPlant {
 public:
  explicit SimPlant(const SimPlantConfig& c);

  /// Integrates from the current time to t_ns with the current setpoints held.
  void advance_to(std::int64_t t_ns);

  /// Setpoints take effect from the current time on (the coils then follow with their time constant).
  void set_current_setpoints(const control::CoilVector& current_a) { setpoint_a_ = current_a; }

  std::int64_t now_ns() const { return t_ns_; }
  control::AxisVector position_m() const;
  control::AxisVector velocity_mps() const;
  /// [m/s] true blood velocity per axis at the current time
  control::AxisVector flow_mps() const { return flow_at(control::to_seconds(t_ns_)); }
  /// [T/m] gradient the coils make now
  control::AxisVector gradient_tpm() const;
  const control::CoilVector& coil_current_a() const { return current_a_; }
  const SimPlantConfig& config() const { return c_; }

 private:
  control::AxisVector flow_at(double t_s) const;
  void substep(double dt_s);

  SimPlantConfig c_;
  control::PlantState state_;
  control::CoilVector setpoint_a_;
  control::CoilVector current_a_;
  std::int64_t t_ns_ = 0;
};

}  // namespace ema::sim
