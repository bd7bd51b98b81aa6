// Receive side of the coil link: heartbeats, status, emergencies and bus state of every driver node,
// built from decoded frames. Pure (no OS calls), so that it can be tested and fuzzed without a socket.
#pragma once

#include "drivers/can/bus_event.hpp"
#include "drivers/can/can_link_config.hpp"
#include "drivers/can/protocol.hpp"
#include "hal/coil_bus.hpp"

#include <array>
#include <cstdint>

namespace ema::drivers::can {

/// What the newest status frame of one channel said.
struct ChannelTelemetry {
  bool valid = false;             ///< a status frame passed its checks
  double current_a = 0.0;         ///< [A] measured coil current
  std::int8_t temperature_c = 0;  ///< [degC]
  double supply_v = 0.0;          ///< [V]
  std::uint16_t error_flags = 0;  ///< error_flag bits
  std::int64_t received_ns = 0;   ///< [ns] kernel receive time of that frame
};

/// Counters of everything received that was not applied, by reason.
struct RxCounters {
  std::uint64_t frames = 0;           ///< every frame handed to on_frame()
  std::uint64_t unknown_id = 0;       ///< identifier not expected from a configured node
  std::uint64_t wrong_length = 0;     ///< wrong length or classic/FD format
  std::uint64_t bad_value = 0;        ///< undefined field value
  std::uint64_t e2e_wrong_crc = 0;
  std::uint64_t e2e_wrong_sequence = 0;
  std::uint64_t e2e_repeated = 0;
  std::uint64_t e2e_lost = 0;         ///< frames skipped inside accepted counter jumps
  std::uint64_t emergencies = 0;      ///< accepted emergency frames
  std::uint64_t bus_events = 0;
};

class DriverSupervisor {
 public:
  /// config must have passed validate().
  explicit DriverSupervisor(const CanLinkConfig& config);

  /// Applies one received frame (rx_ns: kernel receive time). Malformed or unexpected frames are counted
  /// and never applied. A frame on an identifier that only the controller sends (setpoints, SYNC, NMT,
  /// the controller's heartbeat) cannot be the controller's own (a socket does not receive what it sends)
  /// and is counted in the report's foreign_sender. Called from the real-time thread; does not allocate.
  void on_frame(const Frame& f, std::int64_t rx_ns);

  /// Applies a bus state change decoded from an error frame. Does not allocate.
  void on_bus_event(const BusEvent& e);

  /// A frame the protocol never uses (extended or remote) arrived: counted as unknown.
  void on_foreign_frame() { ++rx_.frames, ++rx_.unknown_id; }

  /// Re-evaluates heartbeat timeouts at now_ns and returns the picture. Does not allocate.
  const hal::DriverReport& update(std::int64_t now_ns);

  /// Marks every node so that its next boot-up heartbeat asks for an NMT start (after a requested reset).
  void expect_restart();
  /// Marks every node as being started: until it reports operational, each boot-up or pre-operational
  /// heartbeat asks for an NMT start again (a node that boots after the controller's first NMT start would
  /// otherwise stay pre-operational). A node that reboots later, unasked, is reported, not restarted.
  void expect_start();
  /// Ends start-up for every node (the controller stopped them: safe state).
  void cancel_start();
  /// Bit i set: node at index i booted after expect_restart(), or is still pre-operational after
  /// expect_start(), and should be started. Clears the bits.
  std::uint32_t take_nodes_to_start();
  /// Bit i set: while being started (expect_start()) and not already awaiting a reset's boot-up, node i
  /// reported STOPPED with a latch that only the loss of a controller sets (setpoint watchdog expired, or
  /// controller heartbeat lost): the previous controller died and left it latched. It should get an NMT
  /// reset node, after which its boot-up asks for a start (as after expect_restart()). A node stopped for
  /// its own fault (over-current, temperature, supply, internal) is not reset: that stays the operator's.
  /// Asked once per node and start; clears the bits.
  std::uint32_t take_nodes_to_reset();

  hal::DriverReport& report() { return report_; }
  const hal::DriverReport& report() const { return report_; }
  const RxCounters& counters() const { return rx_; }
  /// Telemetry of one channel of the node at node_index (0..node_count-1).
  const ChannelTelemetry& channel(int node_index, int channel) const;
  /// Index of node_id in the configuration, or -1.
  int node_index(std::uint8_t node_id) const;

 private:
  struct NodeRx {
    E2eReceiver heartbeat;
    E2eReceiver status;
    E2eReceiver emcy;
    bool seen = false;
    bool restart_expected = false;
    bool start_pending = false;  ///< started by the controller, not yet seen operational
    std::array<ChannelTelemetry, 16> channels{};
  };

  void on_heartbeat(const Decoded<Heartbeat>& d, std::int64_t rx_ns);
  void on_status(const Decoded<Status>& d, std::int64_t rx_ns);
  void on_emcy(const Decoded<Emcy>& d);
  bool count_decode_error(DecodeError e);
  bool accept(E2eReceiver& rx, std::uint8_t counter);

  hal::DriverReport report_{};
  RxCounters rx_{};
  std::array<NodeRx, hal::kMaxDriverNodes> nodes_{};
  std::array<std::int8_t, kMaxNodeId + 1> index_of_node_{};
  std::uint8_t controller_node_id_;
  std::int64_t heartbeat_timeout_ns_;
  double scale_a_per_count_;
  std::uint32_t nodes_to_start_ = 0;
  std::uint32_t nodes_to_reset_ = 0;
};

}  // namespace ema::drivers::can
