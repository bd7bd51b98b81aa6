// The [control] section: which control law runs (the GLC, or a baseline for comparison).
#pragma once

#include "firmware/config_reader.hpp"

#include <optional>

namespace ema::firmware {

struct ControllerConfig;

enum class ControlLaw { kGlc };

struct LawConfig {
  ControlLaw law = ControlLaw::kGlc;
};

/// Reads [control] (optional: the GLC when absent) into c.law.
void read_control_law(std::optional<Section> s, ControllerConfig& c);

}  // namespace ema::firmware
