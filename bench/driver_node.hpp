// One emulated coil driver node, as docs/can-protocol.md specifies the driver side: NMT states,
// heartbeat, per-channel status, emergencies, E2E checks of received setpoints, SYNC-applied setpoints,
// first-order coil current dynamics (L, R), current limits and the latching setpoint watchdog.
//
// Pure: frames in, frames out, time passed in; no socket, so every rule is unit-tested. Not real-time code
// (the bench simulator is a test tool): the outbox is a std::vector.
#pragma once

#include "bench/fault_window.hpp"

#include "drivers/can/e2e.hpp"
#include "drivers/can/protocol.hpp"

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

namespace ema::bench {

/// One output channel of a node: which coil of the configuration it drives and its electrical model.
struct NodeChannel {
  std::uint8_t channel = 0;     ///< 0..15, output of this node
  int coil_index = 0;           ///< 0..15, position of the coil in the setpoint frames
  double inductance_h = 1e-3;   ///< [H]
  double resistance_ohm = 1.0;  ///< [ohm]
  double current_limit_a = 5.0; ///< [A] the amplifier never drives more than this
  // A bench that differs from its configuration (bench/bench_truth.hpp):
  int physical_coil = -1;       ///< coil of the field stage this channel is cabled to; -1: coil_index
  double polarity = 1.0;        ///< -1: drives (and measures) the opposite of its setpoint
  bool dead = false;            ///< output stays at 0 A
  double temperature_rise_c_per_a2 = 0.0;  ///< [degC/A^2] steady heating of the output stage
  double thermal_time_constant_s = 2.0;    ///< [s]
};

struct NodeConfig {
  std::uint8_t node_id = 1;
  std::vector<NodeChannel> channels;
  bool fd = false;
  double current_scale_a_per_count = 0.01;   ///< [A/count]
  std::int64_t cycle_ns = 1'000'000;         ///< [ns] controller's setpoint period
  int watchdog_cycles = 3;
  std::int64_t heartbeat_period_ns = 100'000'000;
  std::int64_t status_period_ns = 20'000'000;  ///< [ns] each channel's status period
  std::uint8_t controller_node_id = 0x7F;
  std::int64_t controller_heartbeat_timeout_ns = 300'000'000;  ///< 3 x the controller's period
  double temperature_c = 35.0;  ///< [degC] reported while healthy
  double supply_v = 48.0;       ///< [V]
};

/// Faults this node injects on itself, each in its spans of bench time (bench/fault_window.hpp).
struct NodeFaults {
  FaultWindows heartbeat_stop;    ///< sends no heartbeat
  /// reports 95 degC, de-energizes and sends EMCY 0x4210 as a span begins; the temperature is normal
  /// again after it, and the latch stays until an NMT reset
  FaultWindows over_temperature;
  /// Once operational within a span, drops to pre-operational unasked, once a span (a node's own error
  /// behaviour, or another master's NMT): outputs to zero, heartbeats say 0x7F, no EMCY
  FaultWindows pre_operational;
};

struct NodeCounters {
  std::uint64_t setpoint_frames = 0;    ///< setpoint frames holding one of this node's coils
  std::uint64_t e2e_ok = 0;             ///< setpoint frames passing their E2E check
  // E2E rejections of every protected frame the node reads (setpoints and the controller's heartbeat):
  std::uint64_t e2e_wrong_crc = 0;
  std::uint64_t e2e_repeated = 0;
  std::uint64_t e2e_wrong_sequence = 0;
  std::uint64_t wrong_length = 0;       ///< frames of a known identifier with a wrong length or format
  std::uint64_t syncs = 0;
  std::uint64_t syncs_applied = 0;      ///< SYNCs that applied new setpoints
  std::uint64_t syncs_skipped = 0;      ///< SYNCs in OPERATIONAL without a complete valid set
  std::uint64_t currents_limited = 0;   ///< setpoints reduced to the channel's current limit
  std::uint64_t watchdog_expiries = 0;
  std::uint64_t emergencies = 0;        ///< EMCY frames sent
  std::uint64_t nmt = 0;
};

class DriverNode {
 public:
  static constexpr double kOverTemperatureC = 95.0;  ///< [degC] reported by the over-temperature fault

  DriverNode(const NodeConfig& config, const NodeFaults& faults = {});

  /// Power-on at t_ns: boot-up heartbeat, then PRE-OPERATIONAL.
  void power_on(std::int64_t t_ns);

  /// A frame from the bus at t_ns (the node's own frames are never fed back).
  void on_frame(const drivers::can::Frame& f, std::int64_t t_ns);

  /// Advances the coil currents to t_ns, runs the watchdogs and queues due heartbeats and status frames.
  void tick(std::int64_t t_ns);

  /// The emulator itself did not run for the stall_ns that ended at now_ns (its process was descheduled):
  /// shifts the watchdogs' references from before the stall by it, so a stall of the emulator is not
  /// blamed on the controller. References set at now_ns, by frames that waited in the queue during the
  /// stall, are left alone: shifting them too would count the stall twice. A real driver's firmware never
  /// stalls; on a loaded host (User-Mode Linux on a busy machine) the emulator does.
  void forgive(std::int64_t stall_ns, std::int64_t now_ns) {
    const std::int64_t stall_began = now_ns - stall_ns;
    if (last_applied_ns_ < stall_began) last_applied_ns_ += stall_ns;
    if (last_controller_heartbeat_ns_ < stall_began) last_controller_heartbeat_ns_ += stall_ns;
  }

  /// Frames queued since the previous call, in order.
  std::vector<drivers::can::Frame> take_outbox();

  drivers::can::NodeState state() const { return state_; }
  bool latched() const { return latched_; }
  std::uint16_t error_flags() const { return flags_; }
  /// [A] actual current of channel index k (index into NodeConfig::channels)
  double current_a(std::size_t k) const { return current_a_[k]; }
  double target_a(std::size_t k) const { return target_a_[k]; }
  const NodeConfig& config() const { return c_; }
  const NodeCounters& counters() const { return n_; }

 private:
  struct GroupRx {
    bool needed = false;
    drivers::can::E2eReceiver rx{1};
    bool pending = false;
    std::uint8_t counter = 0;
    std::array<std::int16_t, drivers::can::kMaxCoils> counts{};
  };

  void boot(std::int64_t t_ns);
  void on_nmt(const drivers::can::Nmt& m, std::int64_t t_ns);
  void enter_pre_operational();  ///< outputs at zero, setpoints no longer applied
  void on_setpoint(int group, bool crc_ok, std::uint8_t counter, const std::int16_t* counts, int n);
  void on_sync(std::uint8_t counter, std::int64_t t_ns);
  void de_energize(std::uint16_t flag, std::uint16_t emcy, std::uint8_t reg, std::uint16_t detail);
  void send_heartbeat(drivers::can::NodeState state);
  void send_status(std::size_t k);
  void send_emcy(std::uint16_t code, std::uint8_t reg, std::uint16_t detail);
  int group_of(int coil) const;

  NodeConfig c_;
  NodeFaults faults_;
  drivers::can::NodeState state_ = drivers::can::NodeState::kBootUp;
  bool powered_ = false;
  bool latched_ = false;
  bool over_temperature_ = false;
  std::size_t preop_spans_done_ = 0;  ///< spans of pre_operational whose drop has happened or passed
  std::uint16_t flags_ = 0;
  std::array<GroupRx, drivers::can::kSetpointGroups + 1> groups_{};  // index 0: the FD frame
  std::vector<double> target_a_;
  std::vector<double> current_a_;
  std::vector<double> temperature_rise_c_;  ///< [degC] above NodeConfig::temperature_c, per channel
  std::int64_t t_ns_ = 0;
  std::int64_t last_applied_ns_ = 0;
  bool watchdog_armed_ = false;  ///< a setpoint was applied since NMT start
  std::int64_t last_controller_heartbeat_ns_ = 0;
  drivers::can::E2eReceiver controller_hb_rx_{2};
  int failed_syncs_ = 0;
  bool e2e_emcy_sent_ = false;
  std::int64_t next_heartbeat_ns_ = 0;
  std::vector<std::int64_t> next_status_ns_;
  std::uint8_t hb_counter_ = 0;
  std::uint8_t status_counter_ = 0;
  std::uint8_t emcy_counter_ = 0;
  bool emergency_active_ = false;
  std::vector<drivers::can::Frame> outbox_;
  NodeCounters n_{};
};

}  // namespace ema::bench
