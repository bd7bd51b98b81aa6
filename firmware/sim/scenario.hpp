// A scenario: a configuration plus what the simulation needs to play it ([sim]: the plant's flow and
// start, the tracker, the operator's script, the injected faults). The board's configuration
// (firmware/config/config.hpp) knows nothing of it; the executables that simulate compose the two.
#pragma once

#include "control/flow.hpp"
#include "control/types.hpp"
#include "firmware/config/config.hpp"
#include "sim_hal/scripted_joystick.hpp"
#include "sim_hal/sim_coil_drivers.hpp"
#include "sim_hal/sim_position_sensor.hpp"

#include <limits>
#include <string>
#include <vector>

namespace ema::firmware {

/// [s] The plant's RK4 step unless sim.substep_s says otherwise (or the loop period, if shorter): z = a1 h
/// = 0.154 in the shipped vessel, where one step's error is z^5 / 120 (docs/physics.md, "Integration step").
inline constexpr double kDefaultSubstepS = 1e-3;

/// Inputs and physics of a simulated run (the [sim] section).
struct SimulationConfig {
  double duration_s = 20.0;   ///< [s] virtual time the run lasts
  double substep_s = kDefaultSubstepS;  ///< [s] the plant's integration step
  control::FlowProfile flow;
  int flow_axis = 0;
  sim::SimSensorConfig sensor;
  double coil_time_constant_s = 0.0;  ///< [s] first-order lag of the simulated coil currents
  control::AxisVector initial_position_m = control::AxisVector::Zero();
  std::vector<sim::JoystickKeyframe> joystick;  ///< the operator's script ([sim.joystick])
  sim::SimDriverFaults faults;
  /// [s] fault injection: the joystick goes silent from then on (never by default), up to the until (inf:
  /// for ever; sim_hal/fault_window.hpp)
  double joystick_disconnect_after_s = std::numeric_limits<double>::infinity();
  double joystick_disconnect_until_s = std::numeric_limits<double>::infinity();
  /// [s] fault injection: from then on the estimator's velocity is NaN while it reports itself healthy, up
  /// to the until
  double estimate_non_finite_after_s = std::numeric_limits<double>::infinity();
  double estimate_non_finite_until_s = std::numeric_limits<double>::infinity();
  double actuation_error = 0.0;  ///< [1] relative error of the bench's true matrix vs. the calibrated one
  /// the plant's drag: the vector form (the physics); no key sets kPerAxis, the former model, which only
  /// the drag study (tools/drag_study) runs to measure what the vector form changes
  control::DragModel drag = control::DragModel::kVector;
  /// the Kalman estimator is handed the plant's true heart rate every cycle instead of tracking it from
  /// its prior: no key sets it; the comparison's known-rate reference (tools/compare) runs with it
  bool heart_rate_known = false;
};

/// A configuration plus the simulation's inputs: what ema-controller runs on the simulated HAL, what
/// ema-bench-sim emulates, what the comparison varies.
struct Scenario : ControllerConfig {
  SimulationConfig sim;
  bool has_sim = false;  ///< a [sim] section was given (required on the simulated HAL)
  /// Pre-flight findings that do not stop the run, each "file: key = value: what it costs" (scenario.cpp).
  std::vector<std::string> preflight_warnings;
};

/// The reader of [sim] for load_config(), filling out. Refuses a simulated HAL without [sim], and a
/// scripted operator (joystick.source = "scripted") without a [sim.joystick] script.
SectionReader sim_section_reader(Scenario& out);

/// Reads and validates a scenario file (the board's sections, [sim], and the readers in extra). [bench]
/// is left to ema-bench-sim unless extra reads it. Throws ConfigError naming file, key, value and range.
Scenario load_scenario(const std::string& path, const ConfigOverrides& overrides = {},
                       std::vector<SectionReader> extra = {});

}  // namespace ema::firmware
