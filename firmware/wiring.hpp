// What every executable builds the same way from a validated configuration: the control stack's and the
// loop's configuration and the estimator. Each wiring (simulation, CAN) adds only its HAL objects.
#pragma once

#include "control/control_stack.hpp"
#include "control/state_estimator.hpp"
#include "firmware/config/config.hpp"
#include "firmware/controller_loop.hpp"
#include "firmware/rt/fixed_rate_runner.hpp"

#include <memory>

namespace ema::firmware {

/// [ns] The loop period of cfg.
std::int64_t loop_period_ns(const ControllerConfig& cfg);

/// The fixed-rate runner's configuration of cfg ([runtime], the loop period, the overrun limit); throws
/// naming the file and [runtime] when it is refused. Start-up only.
rt::RunnerConfig runner_config(const ControllerConfig& cfg);

/// The control stack (law, cap, allocation) of cfg.
control::ControlStackConfig make_stack_config(const ControllerConfig& cfg);

/// The loop's configuration (reference mode, waypoints, supervisor limits) of cfg.
LoopConfig make_loop_config(const ControllerConfig& cfg);

/// The estimator cfg names, for estimators that need nothing but measurements (the Kalman filter or the
/// simple observer). The simulation's truth estimator is built by the simulation, which owns the plant.
/// Start-up only: allocates.
std::unique_ptr<control::StateEstimator> make_measurement_estimator(const ControllerConfig& cfg);

}  // namespace ema::firmware
