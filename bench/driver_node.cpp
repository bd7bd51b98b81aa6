#include "bench/driver_node.hpp"

#include <algorithm>
#include <cmath>

namespace ema::bench {

using namespace drivers::can;

DriverNode::DriverNode(const NodeConfig& config, const NodeFaults& faults) : c_(config), faults_(faults) {
  target_a_.assign(c_.channels.size(), 0.0);
  current_a_.assign(c_.channels.size(), 0.0);
  temperature_rise_c_.assign(c_.channels.size(), 0.0);
  next_status_ns_.assign(c_.channels.size(), 0);
  for (const NodeChannel& ch : c_.channels) groups_[static_cast<std::size_t>(group_of(ch.coil_index))].needed = true;
}

int DriverNode::group_of(int coil) const { return c_.fd ? 0 : coil / kCoilsPerGroup + 1; }

void DriverNode::power_on(std::int64_t t_ns) {
  powered_ = true;
  t_ns_ = t_ns;
  boot(t_ns);
}

void DriverNode::boot(std::int64_t t_ns) {
  // Reset node: the latch, the flags and every E2E history are cleared; counters restart at 0.
  const bool had_emergency = emergency_active_;
  latched_ = false;
  flags_ = over_temperature_ ? error_flag::kOverTemperature : 0;
  std::fill(target_a_.begin(), target_a_.end(), 0.0);
  for (GroupRx& g : groups_) {
    g.rx.reset();
    g.pending = false;
  }
  controller_hb_rx_.reset();
  failed_syncs_ = 0;
  e2e_emcy_sent_ = false;
  hb_counter_ = status_counter_ = emcy_counter_ = 0;
  send_heartbeat(NodeState::kBootUp);
  state_ = NodeState::kPreOperational;
  next_heartbeat_ns_ = t_ns + c_.heartbeat_period_ns;
  // Channels' status frames are spread over the status period.
  const auto n = static_cast<std::int64_t>(c_.channels.size());
  for (std::size_t k = 0; k < c_.channels.size(); ++k)
    next_status_ns_[k] = t_ns + c_.status_period_ns * static_cast<std::int64_t>(k + 1) / (n > 0 ? n : 1);
  if (had_emergency) {
    emergency_active_ = false;
    send_emcy(emcy_code::kNoError, 0, 0);  // CiA 301: error reset
  }
  if (over_temperature_) de_energize(error_flag::kOverTemperature, emcy_code::kOverTemperature,
                                     error_register::kTemperature, static_cast<std::uint16_t>(kOverTemperatureC));
}

void DriverNode::on_frame(const Frame& f, std::int64_t t_ns) {
  if (!powered_) return;
  const Classified k = classify(f.id);
  switch (k.kind) {
    case MessageKind::kNmt: {
      const Decoded<Nmt> d = decode_nmt(f);
      if (d.ok()) on_nmt(d.message, t_ns);
      else ++n_.wrong_length;
      break;
    }
    case MessageKind::kSync: {
      const Decoded<Sync> d = decode_sync(f);
      if (d.ok()) on_sync(d.message.counter, t_ns);
      else ++n_.wrong_length;
      break;
    }
    case MessageKind::kSetpointGroup: {
      if (c_.fd || !groups_[k.node_id].needed) break;
      const Decoded<SetpointGroup> d = decode_setpoint_group(f);
      if (d.error != DecodeError::kNone && d.error != DecodeError::kWrongCrc) {
        ++n_.wrong_length;
        break;
      }
      const std::uint8_t counter = static_cast<std::uint8_t>(f.data[6] & 0x0FU);
      on_setpoint(k.node_id, d.ok(), counter, d.message.current_counts.data(), kCoilsPerGroup);
      break;
    }
    case MessageKind::kSetpointFd: {
      if (!c_.fd) break;
      const Decoded<SetpointFd> d = decode_setpoint_fd(f);
      if (d.error != DecodeError::kNone && d.error != DecodeError::kWrongCrc) {
        ++n_.wrong_length;
        break;
      }
      on_setpoint(0, d.ok(), static_cast<std::uint8_t>(f.data[30] & 0x0FU), d.message.current_counts.data(), kMaxCoils);
      break;
    }
    case MessageKind::kHeartbeat: {
      if (k.node_id != c_.controller_node_id) break;
      // The controller's heartbeat is E2E-protected too; its rejections count with the setpoints'.
      const Decoded<Heartbeat> d = decode_heartbeat(f);
      if (d.error == DecodeError::kWrongCrc) {
        ++n_.e2e_wrong_crc;
        break;
      }
      if (!d.ok()) {
        ++n_.wrong_length;
        break;
      }
      switch (controller_hb_rx_.check(true, d.message.counter)) {
        case E2eStatus::kOk: last_controller_heartbeat_ns_ = t_ns; break;
        case E2eStatus::kRepeated: ++n_.e2e_repeated; break;
        case E2eStatus::kWrongSequence: ++n_.e2e_wrong_sequence; break;
        default: break;
      }
      break;
    }
    default: break;  // other nodes' traffic
  }
}

void DriverNode::enter_pre_operational() {
  state_ = NodeState::kPreOperational;
  std::fill(target_a_.begin(), target_a_.end(), 0.0);
}

void DriverNode::on_nmt(const Nmt& m, std::int64_t t_ns) {
  if (m.node_id != kNmtAllNodes && m.node_id != c_.node_id) return;
  ++n_.nmt;
  switch (m.command) {
    case NmtCommand::kStart:
      // A latched node stays STOPPED: only a reset clears the latch.
      if (latched_ || state_ == NodeState::kOperational) break;
      state_ = NodeState::kOperational;
      flags_ = static_cast<std::uint16_t>(flags_ & ~error_flag::kDeEnergized);
      // The setpoint watchdog is armed by the first applied setpoint: until then the outputs are at zero
      // anyway, and a controller slow to send its first cycle is not a fault.
      watchdog_armed_ = false;
      last_controller_heartbeat_ns_ = t_ns;
      failed_syncs_ = 0;
      break;
    case NmtCommand::kStop:
      state_ = NodeState::kStopped;
      std::fill(target_a_.begin(), target_a_.end(), 0.0);
      flags_ |= error_flag::kDeEnergized;
      break;
    case NmtCommand::kEnterPreOperational:
      if (!latched_) enter_pre_operational();
      break;
    case NmtCommand::kResetNode:
    case NmtCommand::kResetCommunication:
      boot(t_ns);
      break;
  }
}

void DriverNode::on_setpoint(int group, bool crc_ok, std::uint8_t counter, const std::int16_t* counts, int n) {
  ++n_.setpoint_frames;
  GroupRx& g = groups_[static_cast<std::size_t>(group)];
  switch (g.rx.check(crc_ok, counter)) {
    case E2eStatus::kOk:
      ++n_.e2e_ok;
      g.pending = true;
      g.counter = counter;
      std::copy(counts, counts + n, g.counts.begin());
      break;
    case E2eStatus::kWrongCrc: ++n_.e2e_wrong_crc; break;
    case E2eStatus::kRepeated: ++n_.e2e_repeated; break;
    case E2eStatus::kWrongSequence: ++n_.e2e_wrong_sequence; break;
    case E2eStatus::kNoNewData: break;
  }
}

void DriverNode::on_sync(std::uint8_t counter, std::int64_t t_ns) {
  ++n_.syncs;
  if (state_ != NodeState::kOperational) {
    for (GroupRx& g : groups_) g.pending = false;
    return;
  }
  bool complete = true;
  for (GroupRx& g : groups_)
    if (g.needed && !(g.pending && g.counter == counter)) complete = false;
  if (complete) {
    for (std::size_t k = 0; k < c_.channels.size(); ++k) {
      const NodeChannel& ch = c_.channels[k];
      const int slot = c_.fd ? ch.coil_index : ch.coil_index % kCoilsPerGroup;
      const double want = counts_to_current(groups_[static_cast<std::size_t>(group_of(ch.coil_index))]
                                                .counts[static_cast<std::size_t>(slot)],
                                            c_.current_scale_a_per_count);
      const double limited = std::clamp(want, -ch.current_limit_a, ch.current_limit_a);
      if (limited != want) ++n_.currents_limited;
      target_a_[k] = ch.dead ? 0.0 : ch.polarity * limited;
    }
    ++n_.syncs_applied;
    last_applied_ns_ = t_ns;
    watchdog_armed_ = true;
    failed_syncs_ = 0;
    flags_ = static_cast<std::uint16_t>(flags_ & ~error_flag::kE2eFailure);
  } else {
    ++n_.syncs_skipped;
    for (GroupRx& g : groups_)
      if (g.needed && !g.pending) g.rx.no_new_data();
    // More consecutive failures than the watchdog tolerates: an E2E emergency (the watchdog latches too).
    if (++failed_syncs_ > c_.watchdog_cycles && !e2e_emcy_sent_) {
      e2e_emcy_sent_ = true;
      flags_ |= error_flag::kE2eFailure;
      send_emcy(emcy_code::kE2eFailure, error_register::kCommunication, static_cast<std::uint16_t>(failed_syncs_));
    }
  }
  for (GroupRx& g : groups_) g.pending = false;
}

void DriverNode::de_energize(std::uint16_t flag, std::uint16_t emcy, std::uint8_t reg, std::uint16_t detail) {
  std::fill(target_a_.begin(), target_a_.end(), 0.0);
  flags_ |= static_cast<std::uint16_t>(flag | error_flag::kDeEnergized);
  latched_ = true;
  state_ = NodeState::kStopped;
  emergency_active_ = true;
  send_emcy(emcy, reg, detail);
}

void DriverNode::tick(std::int64_t t_ns) {
  if (!powered_) return;
  const double dt_s = static_cast<double>(t_ns - t_ns_) * 1e-9;
  if (dt_s > 0) {
    // First-order current loop: L di/dt = R (i_target - i), exact for a target held over dt.
    for (std::size_t k = 0; k < c_.channels.size(); ++k) {
      const NodeChannel& ch = c_.channels[k];
      const double a = std::exp(-dt_s * ch.resistance_ohm / ch.inductance_h);
      current_a_[k] = target_a_[k] + (current_a_[k] - target_a_[k]) * a;
      // Output-stage heating, first order towards k i^2.
      const double rise_c = ch.temperature_rise_c_per_a2 * current_a_[k] * current_a_[k];
      const double b = std::exp(-dt_s / ch.thermal_time_constant_s);
      temperature_rise_c_[k] = rise_c + (temperature_rise_c_[k] - rise_c) * b;
    }
    t_ns_ = t_ns;
  }
  const bool hot = window_at(faults_.over_temperature, t_ns) != nullptr;
  if (hot && !over_temperature_) {
    over_temperature_ = true;
    de_energize(error_flag::kOverTemperature, emcy_code::kOverTemperature, error_register::kTemperature,
                static_cast<std::uint16_t>(kOverTemperatureC));
  }
  over_temperature_ = hot;  // cooled down: the flag and the latch stay until a reset
  const FaultWindows& preop = faults_.pre_operational;
  while (preop_spans_done_ < preop.size() && t_ns >= preop[preop_spans_done_].to_ns) ++preop_spans_done_;
  if (preop_spans_done_ < preop.size() && preop[preop_spans_done_].contains(t_ns) &&
      state_ == NodeState::kOperational) {
    ++preop_spans_done_;
    enter_pre_operational();  // as NMT "enter pre-operational" would: outputs off, no EMCY
  }
  if (state_ == NodeState::kOperational) {
    if (watchdog_armed_ && t_ns - last_applied_ns_ > static_cast<std::int64_t>(c_.watchdog_cycles) * c_.cycle_ns) {
      ++n_.watchdog_expiries;
      de_energize(error_flag::kWatchdogExpired, emcy_code::kWatchdogExpired, error_register::kCommunication,
                  static_cast<std::uint16_t>(c_.watchdog_cycles));
    } else if (t_ns - last_controller_heartbeat_ns_ > c_.controller_heartbeat_timeout_ns) {
      de_energize(error_flag::kControllerHeartbeatLost, emcy_code::kControllerHeartbeatLost,
                  error_register::kCommunication, 0);
    }
  }
  if (t_ns >= next_heartbeat_ns_) {
    next_heartbeat_ns_ += c_.heartbeat_period_ns;
    if (next_heartbeat_ns_ <= t_ns) next_heartbeat_ns_ = t_ns + c_.heartbeat_period_ns;  // after a stall
    if (!window_at(faults_.heartbeat_stop, t_ns)) send_heartbeat(state_);
  }
  for (std::size_t k = 0; k < c_.channels.size(); ++k) {
    if (t_ns < next_status_ns_[k]) continue;
    next_status_ns_[k] += c_.status_period_ns;
    if (next_status_ns_[k] <= t_ns) next_status_ns_[k] = t_ns + c_.status_period_ns;
    send_status(k);
  }
}

void DriverNode::send_heartbeat(NodeState state) {
  Heartbeat h;
  h.node_id = c_.node_id;
  h.state = state;
  h.error_flags = flags_;
  h.counter = hb_counter_;
  hb_counter_ = e2e_next_counter(hb_counter_);
  outbox_.push_back(encode(h));
}

void DriverNode::send_status(std::size_t k) {
  Status s;
  s.node_id = c_.node_id;
  s.channel = c_.channels[k].channel;
  // Status counts are int16 (not the setpoints' 12 bits), so an over-current stays visible.
  const double counts = std::round(current_a_[k] / c_.current_scale_a_per_count);
  s.current_counts = static_cast<std::int16_t>(std::clamp(counts, -32767.0, 32767.0));
  const double temperature_c = c_.temperature_c + temperature_rise_c_[k];
  s.temperature_c = static_cast<std::int8_t>(
      over_temperature_ ? kOverTemperatureC : std::clamp(std::round(temperature_c), -128.0, 127.0));
  s.error_flags = flags_;
  s.supply_counts = static_cast<std::uint8_t>(std::clamp(c_.supply_v / kSupplyVoltsPerCount, 0.0, 255.0));
  s.counter = status_counter_;
  status_counter_ = e2e_next_counter(status_counter_);
  outbox_.push_back(encode(s));
}

void DriverNode::send_emcy(std::uint16_t code, std::uint8_t reg, std::uint16_t detail) {
  Emcy e;
  e.node_id = c_.node_id;
  e.error_code = code;
  e.error_register = reg;
  e.channel = kEmcyWholeNode;
  e.detail = detail;
  e.counter = emcy_counter_;
  emcy_counter_ = e2e_next_counter(emcy_counter_);
  ++n_.emergencies;
  outbox_.push_back(encode(e));
}

std::vector<Frame> DriverNode::take_outbox() {
  std::vector<Frame> out;
  out.swap(outbox_);
  return out;
}

}  // namespace ema::bench
