// The configuration of one bench or one scenario (a scenario is a configuration plus scripted inputs).
//
// Loaded from TOML and validated completely before anything is energized; every error names the file,
// the key, the value and the allowed range (firmware/config_reader.hpp).
#pragma once

#include "control/flow.hpp"
#include "control/estimation/estimator_config.hpp"
#include "control/model_observer.hpp"
#include "control/plant.hpp"
#include "control/reference_shaper.hpp"
#include "control/tuning.hpp"
#include "control/types.hpp"
#include "firmware/can_config.hpp"
#include "firmware/controller_loop.hpp"
#include "firmware/joystick_setup.hpp"
#include "firmware/law_config.hpp"
#include "firmware/runtime_config.hpp"
#include "firmware/supervisor_config.hpp"
#include "sim_hal/scripted_joystick.hpp"
#include "sim_hal/sim_coil_drivers.hpp"
#include "sim_hal/sim_position_sensor.hpp"

#include <string>
#include <vector>

namespace ema::firmware {

enum class EstimatorKind { kKalman, kObserver, kTruth };
enum class FlowKnowledge { kEstimate, kZero, kKnown };
enum class HalKind { kSim, kCan };

/// Inputs and physics of a simulated run (the [sim] section).
struct SimulationConfig {
  double duration_s = 20.0;
  double substep_s = 1e-4;
  control::FlowProfile flow;
  int flow_axis = 0;
  sim::SimSensorConfig sensor;
  double coil_time_constant_s = 0.0;
  control::AxisVector initial_position_m = control::AxisVector::Zero();
  std::vector<sim::JoystickKeyframe> joystick;
  sim::SimDriverFaults faults;
  double joystick_disconnect_after_s = 1e300;  ///< fault injection: the joystick goes silent
  /// [s] fault injection: from then on the estimator's velocity is NaN while it reports itself healthy
  double estimate_non_finite_after_s = std::numeric_limits<double>::infinity();
  double actuation_error = 0.0;  ///< [1] relative error of the bench's true matrix vs. the calibrated one
};

struct ControllerConfig {
  std::string file;
  std::string name;
  std::string description;
  double rate_hz = 1000.0;
  int axes = 1;
  control::PhysicalParams physical;
  control::PlantCoefficients plant;  ///< derived from physical
  control::ImcTuning tuning;
  control::GlcGains gains;           ///< derived from tuning
  control::StabilityReport stability;
  bool anti_windup = true;
  double cap_tpm = 1e-2;
  control::ShaperLimits shaper;
  double max_relative_speed_mps = 0.0;  ///< derived: authority at the cap
  control::ActuationMatrix actuation;
  control::CoilVector current_limit_a;
  double max_condition = 1e3;
  EstimatorKind estimator = EstimatorKind::kObserver;
  FlowKnowledge flow_knowledge = FlowKnowledge::kEstimate;
  control::ModelObserverConfig observer;
  control::estimation::EstimatorConfig kalman;
  ReferenceMode reference_mode = ReferenceMode::kJoystick;
  std::vector<Waypoint> waypoints;
  HalKind hal = HalKind::kSim;
  SimulationConfig sim;   ///< [sim]: required on the simulated HAL; the bench simulator reads it too
  bool has_sim = false;   ///< a [sim] section was given
  LawConfig law;          ///< [control]   (firmware/law_config.cpp)
  CanConfig can;          ///< [can]       (firmware/can_config.cpp)
  SupervisorConfig supervisor;  ///< [supervisor] (firmware/supervisor_config.cpp)
  RuntimeConfig runtime;        ///< [runtime]    (firmware/runtime_config.cpp)
  JoystickSetup joystick;       ///< [joystick]   (firmware/joystick_setup.cpp)

  double period_s() const { return 1.0 / rate_hz; }
};

/// Overrides from the command line, applied before validation.
struct ConfigOverrides {
  bool allow_unstable = false;
};

/// Reads and validates a configuration file. Throws ConfigError naming file, key, value and range.
ControllerConfig load_config(const std::string& path, const ConfigOverrides& overrides = {});

}  // namespace ema::firmware
