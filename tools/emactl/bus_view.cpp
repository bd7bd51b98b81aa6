#include "tools/emactl/bus_view.hpp"

#include "drivers/can/bus_load.hpp"

#include <algorithm>
#include <cmath>

namespace ema::tools::emactl {

using namespace drivers::can;

double worst_case_time_s(const Frame& f, double nominal_bps, double data_bps) {
  if (!f.fd) return classic_frame_bits(f.len, false, true) / nominal_bps;
  const FdFrameBits b = fd_frame_bits(f.len, false, true);
  return b.nominal_phase / nominal_bps + b.data_phase / data_bps;
}

BusView::BusView(std::uint8_t controller_node_id, double scale, double nominal_bps, double data_bps)
    : controller_id_(controller_node_id), scale_(scale), nominal_bps_(nominal_bps), data_bps_(data_bps) {
  traffic_.setpoint_currents_max_a.assign(kMaxCoils, 0.0);
}

NodeView& BusView::node(std::uint8_t id, double t_s) {
  auto [it, fresh] = nodes_.try_emplace(id);
  NodeView& n = it->second;
  if (fresh) {
    n.node_id = id;
    n.first_s = t_s;
  }
  n.last_s = t_s;
  return n;
}

void BusView::clear_channels() {
  for (auto& [id, n] : nodes_) n.channels.clear();
}

void BusView::on_error_frame(const BusEvent&) { ++traffic_.error_frames; }

void BusView::on_heartbeat(const Frame& f, std::uint8_t id, double t_s) {
  ++traffic_.heartbeats;
  const Decoded<Heartbeat> d = decode_heartbeat(f);
  if (id == controller_id_) {
    ++traffic_.controller_heartbeats;
    if (d.ok()) traffic_.last_controller_heartbeat = d.message;
    else ++traffic_.controller_e2e_wrong_crc;
    return;
  }
  NodeView& n = node(id, t_s);
  if (d.error == DecodeError::kWrongCrc) {
    ++n.e2e_wrong_crc;
    return;
  }
  if (!d.ok()) {
    ++n.wrong_length;
    return;
  }
  ++n.heartbeats;
  // One producer counts 0, 1, ... 14, 0: two producers under one ID repeat or jump.
  if (n.last_hb_counter) {
    if (d.message.counter == *n.last_hb_counter) ++n.heartbeat_repeated;
    else if (d.message.counter != e2e_next_counter(*n.last_hb_counter) && d.message.state != NodeState::kBootUp)
      ++n.heartbeat_out_of_order;
  }
  n.last_hb_counter = d.message.counter;
  n.state = d.message.state;
  n.error_flags = d.message.error_flags;
}

void BusView::on_frame(const Frame& f, double t_s) {
  ++traffic_.frames;
  traffic_.bus_time_s += worst_case_time_s(f, nominal_bps_, data_bps_);
  const Classified c = classify(f.id);
  switch (c.kind) {
    case MessageKind::kNmt: ++traffic_.nmt; break;
    case MessageKind::kSync: ++traffic_.sync; break;
    case MessageKind::kSetpointGroup: {
      ++traffic_.setpoints;
      const Decoded<SetpointGroup> d = decode_setpoint_group(f);
      if (!d.ok()) break;
      for (int j = 0; j < kCoilsPerGroup; ++j) {
        auto& m = traffic_.setpoint_currents_max_a[static_cast<std::size_t>(4 * (d.message.group - 1) + j)];
        m = std::max(m, std::abs(counts_to_current(d.message.current_counts[static_cast<std::size_t>(j)], scale_)));
      }
      break;
    }
    case MessageKind::kSetpointFd: {
      ++traffic_.setpoints;
      const Decoded<SetpointFd> d = decode_setpoint_fd(f);
      if (!d.ok()) break;
      for (int j = 0; j < kMaxCoils; ++j) {
        auto& m = traffic_.setpoint_currents_max_a[static_cast<std::size_t>(j)];
        m = std::max(m, std::abs(counts_to_current(d.message.current_counts[static_cast<std::size_t>(j)], scale_)));
      }
      break;
    }
    case MessageKind::kHeartbeat: on_heartbeat(f, c.node_id, t_s); break;
    case MessageKind::kStatus: {
      ++traffic_.status;
      NodeView& n = node(c.node_id, t_s);
      const Decoded<Status> d = decode_status(f);
      if (d.error == DecodeError::kWrongCrc) ++n.e2e_wrong_crc;
      if (!d.ok()) {
        if (d.error != DecodeError::kWrongCrc) ++n.wrong_length;
        break;
      }
      ++n.status_frames;
      const Status& s = d.message;
      ChannelView& ch = n.channels[s.channel];
      if (ch.frames == 0) ch.first_s = t_s;
      ch.channel = s.channel;
      ch.current_a = counts_to_current(s.current_counts, scale_);
      ch.temperature_c = s.temperature_c;
      ch.supply_v = s.supply_counts * kSupplyVoltsPerCount;
      ch.error_flags = s.error_flags;
      if (ch.last_counter && *ch.last_counter == s.counter) ++ch.repeated_counter;
      ch.last_counter = s.counter;
      ch.last_s = t_s;
      ++ch.frames;
      break;
    }
    case MessageKind::kEmcy: {
      ++traffic_.emcy;
      NodeView& n = node(c.node_id, t_s);
      const Decoded<Emcy> d = decode_emcy(f);
      if (d.ok()) {
        ++n.emergencies;
        n.last_emcy = d.message;
      } else if (d.error == DecodeError::kWrongCrc) ++n.e2e_wrong_crc;
      else ++n.wrong_length;
      break;
    }
    case MessageKind::kUnknown: ++traffic_.unknown; break;
  }
}

}  // namespace ema::tools::emactl
