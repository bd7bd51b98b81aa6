// What the kernel reports of one network interface, read over rtnetlink with libnl-route-3: existence,
// kind, flags, transmit queue, and for a CAN device (kind "can") its state, bit timing, restart delay,
// control modes and error counters.
#pragma once

#include <cstdint>
#include <string>

namespace ema::firmware::system_check {

struct CanLinkFacts {
  std::string name;
  std::string error;          ///< non-empty when netlink could not be asked (the other fields are unknown)
  bool exists = false;
  std::string kind;           ///< IFLA_INFO_KIND: "can", "vcan", "vxcan", ... ("" when the driver gives none)
  bool can_type = false;      ///< a CAN interface (ARPHRD_CAN), whatever its kind
  bool up = false;            ///< IFF_UP
  std::uint32_t txqueuelen = 0;  ///< [frames]
  bool has_can_info = false;  ///< kind "can": the fields below were read
  std::uint32_t state = 0;           ///< enum can_state (linux/can/netlink.h)
  std::uint32_t bitrate_bps = 0;     ///< [bit/s] nominal; 0 when not set
  std::uint32_t data_bitrate_bps = 0;  ///< [bit/s] CAN FD data phase; 0 when not set
  std::uint32_t restart_ms = 0;      ///< [ms] bus-off restart delay; 0 = never
  std::uint32_t ctrlmode = 0;        ///< CAN_CTRLMODE_* flags
  bool berr_known = false;
  std::uint16_t tx_errors = 0;       ///< transmit error counter
  std::uint16_t rx_errors = 0;       ///< receive error counter
};

/// Asks the kernel for interface name. Never throws; a netlink failure is reported in error.
CanLinkFacts read_can_link(const std::string& name);

}  // namespace ema::firmware::system_check
