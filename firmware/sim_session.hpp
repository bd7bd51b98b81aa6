// Wiring of the loop to the simulated HAL, run in virtual time as fast as the CPU allows.
#pragma once

#include "firmware/config.hpp"
#include "firmware/run_summary.hpp"
#include "hal/telemetry.hpp"

#include <functional>

namespace ema::firmware {

/// One cycle as the simulation saw it: what the loop recorded plus the plant's truth.
struct SimSample {
  hal::TelemetryRecord record;
  control::AxisVector y_true_m = control::AxisVector::Zero();     ///< [m] true position
  control::AxisVector v_true_mps = control::AxisVector::Zero();   ///< [m/s] true velocity
  control::AxisVector vf_true_mps = control::AxisVector::Zero();  ///< [m/s] true flow
};

using SimCycleObserver = std::function<void(const SimSample&)>;

/// Runs the configured scenario for sim.duration_s and returns its summary; on_cycle sees every cycle.
RunSummary run_simulation(const ControllerConfig& cfg, const SimCycleObserver& on_cycle = {});

}  // namespace ema::firmware
