// The [can] section: the CAN link to the coil drivers (drivers/can/can_link_config.hpp) and the position
// stream from the tracking computer (drivers/udp/).
#pragma once

#include "drivers/can/can_link_config.hpp"
#include "drivers/udp/datagram_key.hpp"
#include "firmware/config/config_reader.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ema::firmware {

struct ControllerConfig;

struct CanConfig {
  bool present = false;  ///< a [can] section was given
  drivers::can::CanLinkConfig link;   ///< interface, bit rates, nodes, coil map, periods, watchdog
  std::string position_bind = "127.0.0.1";  ///< [can] position_bind: IPv4 address the controller listens on
  std::uint16_t position_port = 47000;      ///< [can] position_port: UDP port of the position datagrams
  bool position_igtl = false;               ///< [can] position_source = "openigtlink": positions from [igtl]
  std::string position_clock = "same";      ///< [can] position_clock: the datagrams' clock (same|realtime|estimated)
  std::string position_key_file;            ///< [can] position_key_file, resolved; "" = no key
  /// The key read from position_key_file at load (null without one): datagrams must be version 2 with its tag.
  std::shared_ptr<const drivers::udp::DatagramKey> position_key;
  std::vector<std::string> position_allow;  ///< [can] position_allow: IPv4 senders accepted; empty = any
  double position_min_delay_s = 0.0;        ///< [s] [can] position_min_delay_s: known delay the estimate cannot see
  double position_max_age_s = 1.0;          ///< [s] [can] position_max_age_s: the replay window
  double run_duration_s = 0.0;  ///< [s] controller run time; 0 = until SIGINT/SIGTERM
  double driver_wait_s = 1.0;   ///< [s] start-up: every driver's heartbeat must arrive within this
};

/// Reads [can] (required when hal.kind = "can") into c.can. Needs [loop] and [coils] read first; validates
/// the link with CanLinkConfig::validate() (node IDs, coil map, periods, bus load), reads the position
/// key file (refused, naming it, when missing, of the wrong length or open to others), and refuses a
/// non-loopback position_bind without a key.
void read_can(std::optional<Section> s, ControllerConfig& c);

}  // namespace ema::firmware
