#include "drivers/can/driver_supervisor.hpp"

#include <cmath>

namespace ema::drivers::can {

DriverSupervisor::DriverSupervisor(const CanLinkConfig& config)
    : controller_node_id_(config.controller_node_id),
      heartbeat_timeout_ns_(static_cast<std::int64_t>(
          std::llround(config.heartbeat_timeout_factor * config.heartbeat_period_s * 1e9))),
      scale_a_per_count_(config.current_scale_a_per_count) {
  index_of_node_.fill(-1);
  report_.node_count = static_cast<int>(config.node_ids.size());
  for (std::size_t i = 0; i < config.node_ids.size() && i < nodes_.size(); ++i) {
    index_of_node_[config.node_ids[i]] = static_cast<std::int8_t>(i);
    report_.nodes[i].node_id = config.node_ids[i];
    nodes_[i].heartbeat = E2eReceiver(config.e2e_max_delta_counter);
    nodes_[i].status = E2eReceiver(config.e2e_max_delta_counter);
    nodes_[i].emcy = E2eReceiver(config.e2e_max_delta_counter);
  }
}

int DriverSupervisor::node_index(std::uint8_t node_id) const {
  return node_id <= kMaxNodeId ? index_of_node_[node_id] : -1;
}

const ChannelTelemetry& DriverSupervisor::channel(int node_index, int channel) const {
  return nodes_[static_cast<std::size_t>(node_index)].channels[static_cast<std::size_t>(channel & 0x0F)];
}

bool DriverSupervisor::count_decode_error(DecodeError e) {
  switch (e) {
    case DecodeError::kNone: return false;
    case DecodeError::kWrongId: ++rx_.unknown_id; break;
    case DecodeError::kWrongLength:
    case DecodeError::kWrongFormat: ++rx_.wrong_length; break;
    case DecodeError::kWrongCrc:
      ++rx_.e2e_wrong_crc;
      ++report_.e2e_rejected;
      return true;
    case DecodeError::kBadValue: ++rx_.bad_value; break;
  }
  ++report_.rx_unknown;
  return true;
}

bool DriverSupervisor::accept(E2eReceiver& rx, std::uint8_t counter) {
  const std::uint64_t lost_before = rx.lost_frames();
  switch (rx.check(true, counter)) {
    case E2eStatus::kOk:
      rx_.e2e_lost += rx.lost_frames() - lost_before;
      return true;
    case E2eStatus::kRepeated: ++rx_.e2e_repeated; break;
    case E2eStatus::kWrongSequence: ++rx_.e2e_wrong_sequence; break;
    case E2eStatus::kWrongCrc: ++rx_.e2e_wrong_crc; break;
    case E2eStatus::kNoNewData: return false;
  }
  ++report_.e2e_rejected;
  return false;
}

void DriverSupervisor::on_frame(const Frame& f, std::int64_t rx_ns) {
  ++rx_.frames;
  const Classified c = classify(f.id);
  const bool controllers = c.kind == MessageKind::kNmt || c.kind == MessageKind::kSync ||
                           c.kind == MessageKind::kSetpointFd || c.kind == MessageKind::kSetpointGroup ||
                           (c.kind == MessageKind::kHeartbeat && c.node_id == controller_node_id_);
  if (controllers) {
    ++report_.foreign_sender;
    report_.foreign_sender_id = f.id;
    return;
  }
  const bool from_node = c.kind == MessageKind::kHeartbeat || c.kind == MessageKind::kStatus ||
                         c.kind == MessageKind::kEmcy;
  if (!from_node || node_index(c.node_id) < 0) {
    // Unconfigured nodes and identifiers outside the protocol.
    ++rx_.unknown_id;
    ++report_.rx_unknown;
    return;
  }
  switch (c.kind) {
    case MessageKind::kHeartbeat: on_heartbeat(decode_heartbeat(f), rx_ns); break;
    case MessageKind::kStatus: on_status(decode_status(f), rx_ns); break;
    case MessageKind::kEmcy: on_emcy(decode_emcy(f)); break;
    default: break;
  }
}

void DriverSupervisor::on_heartbeat(const Decoded<Heartbeat>& d, std::int64_t rx_ns) {
  if (count_decode_error(d.error)) return;
  const auto i = static_cast<std::size_t>(node_index(d.message.node_id));
  NodeRx& n = nodes_[i];
  if (d.message.state == NodeState::kBootUp) {
    // A rebooted node restarts its counters: its first heartbeat is accepted whatever the counter. It
    // starts without an emergency (CiA 301: its error state is reset); one still present it sends again.
    n.heartbeat.reset();
    n.status.reset();
    n.emcy.reset();
    report_.nodes[i].emergency = false;
    if (n.restart_expected) {
      n.restart_expected = false;
      nodes_to_start_ |= 1U << i;
    }
  }
  if (!accept(n.heartbeat, d.message.counter)) return;
  if (n.start_pending) {
    constexpr std::uint16_t kLostControllerLatch = error_flag::kWatchdogExpired | error_flag::kControllerHeartbeatLost;
    if (d.message.state == NodeState::kOperational) {
      n.start_pending = false;
    } else if (d.message.state == NodeState::kBootUp || d.message.state == NodeState::kPreOperational) {
      nodes_to_start_ |= 1U << i;
    } else if (d.message.state == NodeState::kStopped && !n.restart_expected &&
               (d.message.error_flags & kLostControllerLatch) != 0) {
      // Latched by the loss of a controller before this one: reset it, start it on its boot-up.
      n.restart_expected = true;
      nodes_to_reset_ |= 1U << i;
    }
  }
  hal::DriverNodeStatus& s = report_.nodes[i];
  n.seen = true;
  s.last_heartbeat_ns = rx_ns;
  s.state = static_cast<std::uint8_t>(d.message.state);
  s.error_flags = d.message.error_flags;
}

void DriverSupervisor::on_status(const Decoded<Status>& d, std::int64_t rx_ns) {
  if (count_decode_error(d.error)) return;
  NodeRx& n = nodes_[static_cast<std::size_t>(node_index(d.message.node_id))];
  if (!accept(n.status, d.message.counter)) return;
  ChannelTelemetry& t = n.channels[d.message.channel & 0x0FU];
  t.valid = true;
  t.current_a = counts_to_current(d.message.current_counts, scale_a_per_count_);
  t.temperature_c = d.message.temperature_c;
  t.supply_v = d.message.supply_counts * kSupplyVoltsPerCount;
  t.error_flags = d.message.error_flags;
  t.received_ns = rx_ns;
  // The node's figure for the live view: its hottest output stage.
  float hottest = std::numeric_limits<float>::quiet_NaN();
  for (const ChannelTelemetry& c : n.channels)
    if (c.valid && (std::isnan(hottest) || c.temperature_c > hottest)) hottest = c.temperature_c;
  report_.nodes[static_cast<std::size_t>(node_index(d.message.node_id))].temperature_c = hottest;
}

void DriverSupervisor::on_emcy(const Decoded<Emcy>& d) {
  if (count_decode_error(d.error)) return;
  const auto i = static_cast<std::size_t>(node_index(d.message.node_id));
  if (!accept(nodes_[i].emcy, d.message.counter)) return;
  ++rx_.emergencies;
  hal::DriverNodeStatus& s = report_.nodes[i];
  // CiA 301: error code 0x0000 ("error reset or no error") clears the emergency.
  s.emergency = d.message.error_code != emcy_code::kNoError;
  if (s.emergency) s.emergency_code = d.message.error_code;
}

void DriverSupervisor::on_bus_event(const BusEvent& e) {
  ++rx_.bus_events;
  if (e.bus_off) report_.bus_off = true;
  if (e.restarted) report_.bus_off = false;
  if (e.error_passive) report_.error_passive = true;
  if (e.back_to_active) report_.error_passive = false;
}

const hal::DriverReport& DriverSupervisor::update(std::int64_t now_ns) {
  for (int i = 0; i < report_.node_count; ++i) {
    const auto u = static_cast<std::size_t>(i);
    hal::DriverNodeStatus& s = report_.nodes[u];
    s.heartbeat_ok = nodes_[u].seen && now_ns - s.last_heartbeat_ns <= heartbeat_timeout_ns_;
    // Started or reset by the controller: operational again only once its heartbeat says so (a heartbeat
    // from before an NMT reset still says operational).
    s.operational = s.heartbeat_ok && !nodes_[u].start_pending &&
                    s.state == static_cast<std::uint8_t>(NodeState::kOperational);
    s.restarting = nodes_[u].restart_expected;
  }
  return report_;
}

void DriverSupervisor::expect_restart() {
  for (int i = 0; i < report_.node_count; ++i) nodes_[static_cast<std::size_t>(i)].restart_expected = true;
}

void DriverSupervisor::expect_start() {
  for (int i = 0; i < report_.node_count; ++i) nodes_[static_cast<std::size_t>(i)].start_pending = true;
}

void DriverSupervisor::cancel_start() {
  for (int i = 0; i < report_.node_count; ++i) nodes_[static_cast<std::size_t>(i)].start_pending = false;
  nodes_to_start_ = 0;
  nodes_to_reset_ = 0;
}

std::uint32_t DriverSupervisor::take_nodes_to_reset() {
  const std::uint32_t n = nodes_to_reset_;
  nodes_to_reset_ = 0;
  return n;
}

std::uint32_t DriverSupervisor::take_nodes_to_start() {
  const std::uint32_t n = nodes_to_start_;
  nodes_to_start_ = 0;
  return n;
}

}  // namespace ema::drivers::can
