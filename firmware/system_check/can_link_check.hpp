// Pre-flight: the CAN interface of [can] against the configuration: it exists and is up, its kind (a
// real controller or a virtual bus), its state, bit rate (and CAN FD data rate), restart-ms, txqueuelen
// and error reporting.
#pragma once

#include "drivers/can/can_link_config.hpp"
#include "firmware/system_check/can_link_facts.hpp"
#include "firmware/system_check/check_line.hpp"

#include <vector>

namespace ema::firmware::system_check {

/// [frames] what the controller writes to the socket (drivers/can/can_coil_bus.hpp).
struct TxBurst {
  int per_cycle = 0;        ///< setpoint frames (classic: one per 4 coils; FD: one) + the SYNC, every cycle
  int extra = 0;            ///< at most once in a cycle: the controller's heartbeat + an NMT start per node
  int watchdog_cycles = 0;  ///< can.watchdog_cycles

  /// One cycle's frames at worst: the whole burst is queued in microseconds, long before the first
  /// frame has left (one classic frame takes 111 to 135 us at 1 Mbit/s).
  int worst_cycle() const { return per_cycle + extra; }
  /// The queue that holds every frame of watchdog_cycles cycles while the bus holds them back (traffic,
  /// retransmissions): by then the drivers de-energize anyway, so no write before that returns ENOBUFS.
  int required() const { return per_cycle * watchdog_cycles + extra; }
};

TxBurst tx_burst(const drivers::can::CanLinkConfig& c);

/// [fraction] largest bit rate deviation accepted: a CAN node keeps bit synchronisation while its clock
/// deviates by at most SJW / (20 x bit time in time quanta) (Bosch's CAN bit timing rule); with the
/// common 10 quanta per bit and SJW = 1 that is 1 / 200.
inline constexpr double kBitrateTolerance = 0.005;

/// The lines of the link. When netlink fails, or the interface is missing or not CAN, only the
/// interface line (a failure). Bit-timing lines of a virtual bus (vcan) are warnings: it has no bit
/// timing, so the configured figures cannot be verified.
std::vector<CheckLine> check_can_link(const CanLinkFacts& f, const drivers::can::CanLinkConfig& c);

}  // namespace ema::firmware::system_check
