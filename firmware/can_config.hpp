// The [can] section: the CAN link to the coil drivers (drivers/can/can_link_config.hpp).
#pragma once

#include "firmware/config_reader.hpp"

#include <optional>

namespace ema::firmware {

struct ControllerConfig;

struct CanConfig {
  bool present = false;  ///< a [can] section was given
};

/// Reads [can] (required when hal.kind = "can") into c.can.
void read_can(std::optional<Section> s, ControllerConfig& c);

}  // namespace ema::firmware
