// The [control] section: which control law runs (the GLC, or a baseline for comparison).
#pragma once

#include "control/control_stack.hpp"
#include "control/pid_baseline.hpp"
#include "firmware/config/config_reader.hpp"

#include <optional>

namespace ema::firmware {

struct ControllerConfig;

struct LawConfig {
  /// law = "glc" (the default) or "pid" (the comparison's baseline, control/pid_baseline.hpp)
  control::ControlLawKind law = control::ControlLawKind::kGlc;
  /// Gains of the PID baseline, derived from the plant and the GLC tuning for the same closed-loop
  /// bandwidth (control/pid_baseline.hpp). Derived whatever the law, so that a comparison can switch
  /// the law of a loaded configuration; all zero when they cannot be derived.
  control::PidGains pid;
  /// The drag the GLC cancels: the vector form (the physics, control/glc.hpp). No key sets kPerAxis, the
  /// former law, which only the drag study (tools/drag_study) runs to measure what the vector form changes.
  control::DragModel drag = control::DragModel::kVector;
};

/// Reads [control] (optional: the GLC when absent) into c.law. Needs c.plant and c.gains read first.
/// Throws ConfigError when law = "pid" and no PID gains can be derived from the plant and tuning.
void read_control_law(std::optional<Section> s, ControllerConfig& c);

}  // namespace ema::firmware
