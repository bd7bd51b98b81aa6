// One row of the run log: what the loop recorded, and the plant's truth where the HAL has one.
#pragma once

#include "control/types.hpp"
#include "hal/telemetry.hpp"

#include <optional>

namespace ema::firmware {

/// What only a simulated plant knows: the robot's true state and the true flow.
struct PlantTruth {
  control::AxisVector position_m = control::AxisVector::Zero();  ///< [m] true position
  control::AxisVector velocity_mps = control::AxisVector::Zero();  ///< [m/s] true velocity
  control::AxisVector flow_mps = control::AxisVector::Zero();  ///< [m/s] true blood flow
};

/// One cycle as the log sees it. On the board truth is empty: the log's true columns stay empty rather
/// than carry an estimate under a truth name.
struct LogRow {
  hal::TelemetryRecord record;
  std::optional<PlantTruth> truth;
};

}  // namespace ema::firmware
