// The [supervisor] section: detection times of every fault source (README.md, Faults).
#pragma once

#include "control/types.hpp"
#include "firmware/config/config_reader.hpp"

#include <optional>

namespace ema::firmware {

struct ControllerConfig;

struct SupervisorConfig {
  /// [s] no new position measurement for this long is a fault while the coils are driven; default
  /// max(3 tracker periods, 50 ms).
  double position_timeout_s = 0.05;
  control::AxisVector workspace_min_m = control::AxisVector::Constant(-0.05);  ///< [m] workspace box
  control::AxisVector workspace_max_m = control::AxisVector::Constant(0.05);   ///< [m]
  double joystick_timeout_s = 0.1;  ///< [s] joystick silent this long: hold (not a fault)
  int e2e_fault_count = 10;         ///< end-to-end rejections within e2e_window_s that make a fault
  double e2e_window_s = 1.0;        ///< [s]
  int overrun_fault_count = 3;      ///< consecutive loop overruns that make a fault
  int position_frozen_frames = 10;  ///< frames in a row repeating the one before exactly: fault (0: never)
};

/// Reads [supervisor] (optional: defaults when absent) into c.supervisor; needs [estimator] read first.
void read_supervisor(std::optional<Section> s, ControllerConfig& c);

}  // namespace ema::firmware
