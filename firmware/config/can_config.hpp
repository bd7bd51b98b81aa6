// The [can] section: the CAN link to the coil drivers (drivers/can/can_link_config.hpp) and the position
// stream from the tracking computer (drivers/udp/).
#pragma once

#include "drivers/can/can_link_config.hpp"
#include "firmware/config/config_reader.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace ema::firmware {

struct ControllerConfig;

struct CanConfig {
  bool present = false;  ///< a [can] section was given
  drivers::can::CanLinkConfig link;   ///< interface, bit rates, nodes, coil map, periods, watchdog
  std::string position_bind = "127.0.0.1";  ///< [can] position_bind: IPv4 address the controller listens on
  std::uint16_t position_port = 47000;      ///< [can] position_port: UDP port of the position datagrams
  bool position_igtl = false;               ///< [can] position_source = "openigtlink": positions from [igtl]
  std::string position_clock = "same";      ///< [can] position_clock: the datagrams' clock (same|realtime|estimated)
  double run_duration_s = 0.0;  ///< [s] controller run time; 0 = until SIGINT/SIGTERM
  double driver_wait_s = 1.0;   ///< [s] start-up: every driver's heartbeat must arrive within this
};

/// Reads [can] (required when hal.kind = "can") into c.can. Needs [loop] and [coils] read first; validates
/// the link with CanLinkConfig::validate() (node IDs, coil map, periods, bus load).
void read_can(std::optional<Section> s, ControllerConfig& c);

}  // namespace ema::firmware
