// The [telemetry] section: where and how often the logger thread publishes the live stream
// (docs/telemetry.md).
#pragma once

#include "firmware/config/config_reader.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace ema::firmware {

struct ControllerConfig;

struct TelemetryConfig {
  bool enabled = true;                   ///< publish on the CAN HAL and in a paced simulation
  std::string destination = "127.0.0.1";  ///< IPv4 address of the monitor
  std::uint16_t port = 47100;            ///< UDP port of the monitor
  double rate_hz = 100.0;                ///< [Hz] decimated sample rate, at most the loop's
};

/// Reads [telemetry] (optional: the defaults above when absent) into c.telemetry; after [loop], whose
/// rate bounds the sample rate.
void read_telemetry(std::optional<Section> s, ControllerConfig& c);

}  // namespace ema::firmware
