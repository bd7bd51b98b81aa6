// The physical bench in simulation: coil currents -> gradient (true actuation matrix) -> microrobot plant
// (the vector drag of control/plant.hpp, all axes together), integrated with RK4 at a sub-step of the loop
// period, in blood flowing along one axis.
#pragma once

#include "control/flow.hpp"
#include "control/plant.hpp"
#include "control/types.hpp"

#include <cstdint>
#include <limits>

namespace ema::sim {

struct SimPlantConfig {
  control::PlantCoefficients plant;
  int axes = 1;
  control::FlowProfile flow;
  int flow_axis = 0;                    ///< the vessel axis: flow acts along this axis only
  control::ActuationMatrix actuation;   ///< [T/m/A] the bench's true gradient per ampere
  double coil_time_constant_s = 0.0;    ///< [s] L/R of the coils' current loop; 0 = ideal
  double substep_s = 1e-3;              ///< [s] RK4 step (at most L/R / 10 with non-ideal coils)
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
  control::AxisVector flow_mps() const {
    const double t_s = control::to_seconds(t_ns_);
    return t_s == end_t_s_ ? end_flow_mps_ : flow_at(t_s);
  }
  /// [T/m] gradient the coils make now
  control::AxisVector gradient_tpm() const;
  const control::CoilVector& coil_current_a() const { return current_a_; }
  const SimPlantConfig& config() const { return c_; }

 private:
  control::AxisVector flow_at(double t_s) const;
  void substep(double dt_s, const control::AxisVector& u);

  SimPlantConfig c_;
  control::PlantState state_;
  control::CoilVector setpoint_a_;
  control::CoilVector current_a_;
  std::int64_t t_ns_ = 0;
  /// The flow at the end of the last substep, end_t_s_ = t0 + dt_s: the next substep starts at
  /// to_seconds(t_ns_), most often the same double (then flow_at would give the same value again).
  double end_t_s_ = std::numeric_limits<double>::quiet_NaN();
  control::AxisVector end_flow_mps_ = control::AxisVector::Zero();
};

}  // namespace ema::sim
