// Configuration of the CAN link to the coil drivers. A plain struct: the firmware fills it (for example
// from TOML) and calls validate() once at start-up.
#pragma once

#include "drivers/can/bus_load.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace ema::drivers::can {

/// Where one coil is driven: driver node and output channel on that node.
struct CoilChannel {
  std::uint8_t node_id = 1;  ///< 1..127, one of CanLinkConfig::node_ids
  std::uint8_t channel = 0;  ///< 0..15, output of that node
};

struct CanLinkConfig {
  std::string interface_name = "can0";   ///< SocketCAN interface, e.g. can0, vcan0
  bool fd = false;                       ///< all setpoints in one CAN FD frame per cycle
  double nominal_bitrate_bps = 1e6;      ///< [bit/s] arbitration (and classic) bit rate
  double data_bitrate_bps = 5e6;         ///< [bit/s] CAN FD data-phase bit rate
  double loop_rate_hz = 1000.0;          ///< [Hz] setpoint cycles per second

  std::vector<std::uint8_t> node_ids;    ///< driver nodes on the bus, 1..16 entries, ids 1..127
  std::vector<CoilChannel> coils;        ///< coil index -> (node, channel), 1..16 entries
  double current_scale_a_per_count = 0.01;  ///< [A/count] setpoint and status current scale

  std::uint8_t controller_node_id = 0x7F;   ///< controller heartbeat on 0x700 + this id
  double controller_heartbeat_period_s = 0.1;  ///< [s]
  double heartbeat_period_s = 0.1;       ///< [s] the drivers' heartbeat producer period
  double heartbeat_timeout_factor = 3.0; ///< consumer timeout = factor x producer period (1.5..10)
  double status_period_s = 0.02;         ///< [s] each channel's status period (drivers' setting)
  int watchdog_cycles = 3;               ///< drivers de-energize after this many cycles without setpoints
  std::uint8_t e2e_max_delta_counter = 2;  ///< received counter jumps accepted (1 = no frame lost)

  int rx_buffer_bytes = 1 << 20;         ///< [bytes] SO_RCVBUF requested (the kernel may clamp it)
  /// [fraction of bus time] measured load (every frame on the interface, over kBusLoadWindowNs) at which
  /// the bus is flooded: 0.75..1, above the kMaxBusLoad a configuration's own worst case may plan for.
  double bus_load_limit = 0.9;

  /// Traffic figures for the bus-load computation.
  BusLoadInput bus_load_input() const;

  /// nullopt when usable; otherwise a message naming the field, its value and the allowed range (or the
  /// bus-load numbers). Start-up only (allocates).
  std::optional<std::string> validate() const;
};

}  // namespace ema::drivers::can
