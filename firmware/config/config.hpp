// The configuration of one bench or one scenario (a scenario is a configuration plus scripted inputs).
//
// Loaded from TOML and validated completely before anything is energized; every error names the file,
// the key, the value and the allowed range (firmware/config/config_reader.hpp).
#pragma once

#include "control/authority.hpp"
#include "control/flow.hpp"
#include "control/estimation/estimator_config.hpp"
#include "control/model_observer.hpp"
#include "control/plant.hpp"
#include "control/reference_shaper.hpp"
#include "control/tuning.hpp"
#include "control/types.hpp"
#include "firmware/config/can_config.hpp"
#include "firmware/config/igtl_config.hpp"
#include "firmware/config/config_reader.hpp"
#include "firmware/controller_loop.hpp"
#include "firmware/config/joystick_setup.hpp"
#include "firmware/config/law_config.hpp"
#include "firmware/config/runtime_config.hpp"
#include "firmware/config/telemetry_config.hpp"
#include "firmware/config/supervisor_config.hpp"
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace ema::firmware {

enum class EstimatorKind { kKalman, kObserver, kTruth };
enum class FlowKnowledge { kEstimate, kZero, kKnown };
enum class HalKind { kSim, kCan };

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
  double gradient_cap_tpm = control::kGradientCapLimitTpm;  ///< [T/m] limits.gradient_cap_tpm, as configured
  /// Derived from [coils] and the cap: how far the loop's allocation (the cap, i = A+ g, uniform scaling
  /// at the current limits) reaches along +e_k and -e_k of every axis k < axes, which coil's limit sets
  /// each figure (binding_coil, -1 where the cap does), the worst of them (reachable.worst, worst_axis,
  /// worst_sign) and the worst over every direction, diagonals included (reachable.any_direction_tpm,
  /// informative only). Derivation in control/authority.hpp.
  control::GradientReach reachable;
  /// [T/m] derived: reachable.any_direction_tpm, the effective cap in every direction (the reference may
  /// point anywhere): gradient_cap_tpm where the coils reach further, less where their current limits
  /// bind first, along an axis or a diagonal. The authority
  /// (max_relative_speed_mps) and the ranges of limits.max_speed_mps and limits.max_accel_mps2 follow it.
  double reachable_gradient_tpm = 0.0;
  control::ShaperLimits shaper;
  /// [m/s] derived: authority, the largest steady speed relative to the blood at reachable_gradient_tpm
  /// (control::max_relative_speed_mps); the upper bound of limits.max_speed_mps.
  double max_relative_speed_mps = 0.0;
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
  LawConfig law;          ///< [control]   (firmware/config/law_config.cpp)
  CanConfig can;          ///< [can]       (firmware/config/can_config.cpp)
  IgtlConfig igtl;        ///< [igtl]      (firmware/config/igtl_config.cpp)
  SupervisorConfig supervisor;  ///< [supervisor] (firmware/config/supervisor_config.cpp)
  RuntimeConfig runtime;        ///< [runtime]    (firmware/config/runtime_config.cpp)
  TelemetryConfig telemetry;    ///< [telemetry]  (firmware/config/telemetry_config.cpp)
  JoystickSetup joystick;       ///< [joystick]   (firmware/config/joystick_setup.cpp)
  std::vector<SettingValue> values;  ///< every setting as read, given or defaulted, in reading order

  double period_s() const { return 1.0 / rate_hz; }
};

/// Overrides from the command line, applied before validation.
struct ConfigOverrides {
  bool allow_unstable = false;
};

/// A top-level section that the board's configuration leaves to the executable that composes it (the
/// simulation's [sim], the emulated bench's [bench]). read() gets the section, or nullopt where the file
/// has none, once every section of the board is read; it throws ConfigError as the board's readers do.
struct SectionReader {
  std::string name;
  std::function<void(std::optional<Section>, const ControllerConfig&)> read;
};

/// Reads and validates a configuration file. Throws ConfigError naming file, key, value and range. A
/// top-level table that neither the board nor one of extra reads is refused as unknown.
ControllerConfig load_config(const std::string& path, const ConfigOverrides& overrides = {},
                             const std::vector<SectionReader>& extra = {});

}  // namespace ema::firmware
