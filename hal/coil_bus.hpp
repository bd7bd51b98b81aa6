// The coil driver amplifiers: setpoints out, supervision in.
//
// Calling context: the methods below run on the loop's real-time thread, once per cycle unless their
// comment says otherwise, and never block or allocate; constructors and reset() run at start-up.
#pragma once

#include "control/types.hpp"
#include "hal/controller_state.hpp"

#include <array>
#include <cstdint>
#include <limits>

namespace ema::hal {

/// Outcome of sending one cycle's setpoints.
enum class WriteResult {
  kOk,
  kQueueFull,      ///< interface queue full (ENOBUFS/EAGAIN): frame dropped, counted, never waited on
  kBusOff,         ///< controller is bus-off
  kInterfaceDown,  ///< interface missing or down
  kError,          ///< any other failure of the link
};

/// Coil current setpoints to the driver amplifiers.
class CoilOutput {
 public:
  virtual ~CoilOutput() = default;

  /// Number of coils behind this output.
  virtual int coil_count() const = 0;

  /// Sends one setpoint per coil [A] for this cycle. Called every cycle from the real-time thread; must
  /// not block or allocate.
  virtual WriteResult write_currents(const control::CoilVector& current_a) = 0;

  /// Sends zero current to every coil and asks the drivers to de-energize. Called on a fault or at
  /// shutdown.
  virtual WriteResult write_safe_state() = 0;
  /// Tells the output what the controller is now, for the drivers to see. Called every cycle from the
  /// real-time thread; must not block or allocate. An output without such a message ignores it.
  virtual void report_state(ControllerState /*state*/) {}
};

/// Maximum number of driver nodes on the bus.
inline constexpr int kMaxDriverNodes = 16;

/// What the controller knows about one driver node.
struct DriverNodeStatus {
  std::uint8_t node_id = 0;
  bool heartbeat_ok = false;       ///< a heartbeat arrived within the consumer timeout
  bool emergency = false;          ///< an emergency message arrived and was not cleared
  std::uint8_t state = 0;          ///< node state the driver reports (protocol-defined)
  /// The node applies setpoints. CAN: its heartbeat says NMT operational since the controller last started
  /// or reset it; a driver without such states is operational while alive.
  bool operational = true;
  std::uint16_t error_flags = 0;   ///< error flags the driver reports (protocol-defined)
  std::uint16_t emergency_code = 0;  ///< error code of the last emergency message
  /// The controller reset the node and awaits its boot-up: what it reported before is its old state (an
  /// emergency latched until that reset, for one).
  bool restarting = false;
  std::int64_t last_heartbeat_ns = 0;  ///< [ns] arrival time of the newest heartbeat
  /// [degC] hottest output stage of the node's channels in their newest status frames; NaN: none yet (or a
  /// driver that reports no temperature)
  float temperature_c = std::numeric_limits<float>::quiet_NaN();
};

/// Health of the whole link and of every driver node.
struct DriverReport {
  std::array<DriverNodeStatus, kMaxDriverNodes> nodes{};
  int node_count = 0;
  bool bus_off = false;
  bool error_passive = false;
  bool interface_down = false;
  std::uint64_t tx_queue_full = 0;   ///< setpoint frames dropped at a full interface queue
  std::uint64_t e2e_rejected = 0;    ///< received frames failing their end-to-end check
  std::uint64_t rx_unknown = 0;      ///< received frames with an unexpected identifier or length
  /// Received frames on an identifier that only this controller sends (its setpoints, SYNC, NMT or its
  /// own heartbeat): another sender is on the bus (a second controller, a babbling node, a replay tool).
  std::uint64_t foreign_sender = 0;
  std::uint32_t foreign_sender_id = 0;  ///< identifier of the newest such frame
  /// [fraction of bus time] load measured from every frame on the interface over the last window (a
  /// lower bound: frames without stuff bits), its highest value, and whether it is at or above the
  /// configured limit this cycle: the bus is flooded and the setpoints may not get through.
  double bus_load = 0.0;
  double bus_load_peak = 0.0;
  bool bus_overloaded = false;

  /// True when every configured node is alive and operational, none reports an emergency and the bus is
  /// usable: what arming needs.
  bool all_healthy() const {
    if (bus_off || interface_down) return false;
    for (int i = 0; i < node_count; ++i) {
      const DriverNodeStatus& n = nodes[static_cast<unsigned>(i)];
      if (!n.heartbeat_ok || !n.operational || n.emergency) return false;
    }
    return true;
  }
};

/// Supervision of the driver amplifiers: heartbeats, status, emergencies and the bus itself.
class DriverMonitor {
 public:
  virtual ~DriverMonitor() = default;

  /// Reads whatever the drivers sent since the previous call and returns the current picture.
  virtual const DriverReport& poll(std::int64_t now_ns) = 0;

  /// Asks every driver to clear a latched fault (network-management reset). Operator action only.
  virtual void request_reset() {}
};

}  // namespace ema::hal
