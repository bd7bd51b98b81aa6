// The [supervisor] section: detection times of every fault source and the reactions' timing.
#pragma once

#include "firmware/config_reader.hpp"

#include <optional>

namespace ema::firmware {

struct ControllerConfig;

struct SupervisorConfig {
  bool present = false;
};

/// Reads [supervisor] (optional: defaults when absent) into c.supervisor.
void read_supervisor(std::optional<Section> s, ControllerConfig& c);

}  // namespace ema::firmware
