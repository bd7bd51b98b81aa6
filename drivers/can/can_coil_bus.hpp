// The coil link over SocketCAN: hal::CoilOutput (setpoints + SYNC every cycle) and hal::DriverMonitor
// (heartbeats, status, emergencies, E2E rejections and bus state of every driver node).
#pragma once

#include "drivers/can/bus_load_monitor.hpp"
#include "drivers/can/can_link_config.hpp"
#include "drivers/can/driver_supervisor.hpp"
#include "drivers/can/setpoint_packer.hpp"
#include "drivers/can/socketcan.hpp"
#include "hal/coil_bus.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace ema::drivers::can {

/// Transmit-side counters (the receive side is DriverSupervisor::counters(), the socket's own are
/// CanSocket::counters()).
struct TxCounters {
  std::uint64_t cycles = 0;            ///< write_currents() calls that sent a cycle
  std::uint64_t rejected_inputs = 0;   ///< write_currents() calls with a non-finite or mis-sized vector
  std::uint64_t clamped_currents = 0;  ///< currents saturated to the 12-bit range
  std::uint64_t controller_heartbeats = 0;
  std::uint64_t nmt_commands = 0;
};

class CanCoilBus final : public hal::CoilOutput, public hal::DriverMonitor {
 public:
  struct CreateResult {
    std::unique_ptr<CanCoilBus> bus;
    std::string error;  ///< empty on success; names the field or the interface otherwise
  };

  /// Validates config, opens the socket with filters for the configured nodes' identifiers and the bus
  /// monitor's socket without filters (every frame on the interface, the controller's own included, for
  /// the bus load), and sends NMT start to every node. Start-up only (allocates).
  static CreateResult create(const CanLinkConfig& config);

  int coil_count() const override { return packer_.coil_count(); }

  /// Sends this cycle's setpoint frames and the SYNC. A non-finite or mis-sized vector sends nothing and
  /// returns kError (the drivers' watchdog then de-energizes the coils). Returns kInterfaceDown, kBusOff
  /// or kQueueFull when a frame could not be sent. Called every cycle from the real-time thread; does not
  /// block or allocate.
  hal::WriteResult write_currents(const control::CoilVector& current_a) override;

  /// Sends zero setpoints with a SYNC, then NMT stop to every node. Does not block or allocate.
  hal::WriteResult write_safe_state() override;

  /// Sets the state byte of the controller's heartbeat (CiA 301: starting is pre-operational 0x7F,
  /// operational 0x05, stopped 0x04). Does not block or allocate.
  void report_state(hal::ControllerState state) override;

  /// Drains every received frame (at most 256 a call on each socket; the rest waits a cycle), measures the
  /// bus load from the monitor's frames (DriverReport::bus_load), sends the controller heartbeat when due (on a fixed schedule of its
  /// period from the first poll; after a stall longer than a period, one heartbeat and a new schedule
  /// rather than a burst) and NMT start to nodes that
  /// booted after request_reset(), and re-evaluates heartbeat timeouts. Called every cycle from the
  /// real-time thread; does not block or allocate.
  const hal::DriverReport& poll(std::int64_t now_ns) override;

  /// NMT reset of every node; nodes are started again when their boot-up heartbeat arrives.
  void request_reset() override;

  /// NMT start of every node (sent once by create()). Does not block or allocate.
  hal::WriteResult start_nodes();

  const TxCounters& tx_counters() const { return tx_; }
  const DriverSupervisor& supervisor() const { return supervisor_; }
  const CanSocket& socket() const { return socket_; }
  const CanSocket& monitor_socket() const { return monitor_socket_; }
  const BusLoadMonitor& bus_load() const { return load_; }
  double bus_load_limit() const { return bus_load_limit_; }
  /// [ns] kernel (CLOCK_REALTIME) receive time of the newest frame, for latency diagnostics.
  std::int64_t last_kernel_rx_ns() const { return last_kernel_rx_ns_; }

 private:
  CanCoilBus(const CanLinkConfig& config, CanSocket socket, CanSocket monitor_socket);
  void measure_bus_load();

  hal::WriteResult send_cycle(const CycleFrames& frames);
  hal::WriteResult send_nmt(NmtCommand command, std::uint8_t node_id);
  hal::WriteResult note(SendStatus s);

  SetpointPacker packer_;
  DriverSupervisor supervisor_;
  CanSocket socket_;
  CanSocket monitor_socket_;
  BusLoadMonitor load_;
  double bus_load_limit_;
  std::int64_t newest_monitor_stamp_ns_ = 0;
  CycleFrames cycle_{};
  std::array<std::uint8_t, hal::kMaxDriverNodes> node_ids_{};
  std::uint8_t controller_node_id_;
  std::int64_t controller_heartbeat_period_ns_;
  std::int64_t next_controller_heartbeat_ns_ = 0;
  bool controller_heartbeat_scheduled_ = false;
  std::uint8_t controller_heartbeat_counter_ = 0;
  NodeState controller_state_ = NodeState::kPreOperational;
  std::int64_t last_kernel_rx_ns_ = 0;
  std::int64_t next_link_check_ns_ = 0;
  bool interface_down_ = false;
  TxCounters tx_{};
};

/// The receive filters for a configuration: heartbeat, status and emergency of every configured node, and
/// every identifier the controller sends (to detect another sender on them).
std::vector<IdFilter> receive_filters(const CanLinkConfig& config);

}  // namespace ema::drivers::can
