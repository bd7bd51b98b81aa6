// The SocketCAN interface settings the controller's [can] configuration implies, for bringing the link
// up on the board (packaging/can-link/ema-can-link-up runs `ip link` with them before the service).
//
// Bit rates and CAN FD come from the configuration as they are; restart-ms and txqueuelen are derived:
// - restart_ms: bus-off never recovers with the kernel's default 0. 100 ms lets the interface come back
//   on its own once the bus is healthy; the supervisor has already latched the bus fault (zero current
//   until the operator resets), so an automatic restart energizes nothing.
// - txqueuelen: the frames of the busiest cycle (the setpoint frames, SYNC, the controller heartbeat and
//   an NMT command to every node, docs/can-protocol.md), times kQueuedCycles: the kernel's queue holds
//   that many cycles' worth while the bus is briefly unavailable (error frames, retransmissions, higher
//   priority traffic), so a burst never meets ENOBUFS (at least 4 frames a cycle: 40, above the kernel's
//   default of 10).
// Start-up and tools only (allocates).
#pragma once

#include "drivers/can/can_link_config.hpp"

#include <string>

namespace ema::firmware::can {

/// Cycles of the busiest cycle's frames the interface queue holds.
inline constexpr int kQueuedCycles = 10;
/// [ms] bus-off restart delay.
inline constexpr int kRestartMs = 100;

struct LinkSetup {
  std::string interface_name;
  long bitrate_bps = 0;       ///< [bit/s] nominal
  bool fd = false;
  long data_bitrate_bps = 0;  ///< [bit/s] CAN FD data phase (0 when not FD)
  int restart_ms = kRestartMs;
  int frames_per_busiest_cycle = 0;  ///< setpoint frames + SYNC + controller heartbeat + NMT per node
  int txqueuelen = 0;
};

/// The settings of a validated link configuration.
LinkSetup link_setup(const drivers::can::CanLinkConfig& link);

/// "key=value" lines, one per setting, for ema-can-link-up (and for a person reading them).
std::string format_link_setup(const LinkSetup& s);

}  // namespace ema::firmware::can
