#include "drivers/can/can_coil_bus.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace ema::drivers::can {

namespace {
constexpr std::int64_t kLinkCheckPeriodNs = 100'000'000;  // interface flags are read every 100 ms
constexpr int kMaxFramesPerPoll = 256;  // bounds poll() even on a flooded bus; the rest waits a cycle
}  // namespace

std::vector<IdFilter> receive_filters(const CanLinkConfig& config) {
  // The identifiers the controller owns, too: the socket never receives its own frames, so one of them
  // arriving is another sender (DriverSupervisor::on_frame).
  std::vector<IdFilter> f{{kIdNmt, 0x7FF}, {kIdSync, 0x7FF}, {kIdSetpointFd, 0x7FF},
                          {heartbeat_id(config.controller_node_id), 0x7FF}};
  for (int g = 1; g <= kSetpointGroups; ++g) f.push_back({setpoint_group_id(g), 0x7FF});
  for (const std::uint8_t n : config.node_ids) {
    f.push_back({heartbeat_id(n), 0x7FF});
    f.push_back({status_id(n), 0x7FF});
    f.push_back({emcy_id(n), 0x7FF});
  }
  return f;
}

CanCoilBus::CreateResult CanCoilBus::create(const CanLinkConfig& config) {
  CreateResult r;
  if (auto e = config.validate()) {
    r.error = *e;
    return r;
  }
  CanSocketOptions o;
  o.interface_name = config.interface_name;
  o.fd = config.fd;
  o.filters = receive_filters(config);
  o.rx_buffer_bytes = config.rx_buffer_bytes;
  auto opened = CanSocket::open(o);
  if (!opened.socket) {
    r.error = opened.error;
    return r;
  }
  o.filters.clear();  // the monitor: every identifier
  auto monitor = CanSocket::open(o);
  if (!monitor.socket) {
    r.error = monitor.error;
    return r;
  }
  r.bus.reset(new CanCoilBus(config, std::move(*opened.socket), std::move(*monitor.socket)));
  r.bus->start_nodes();
  return r;
}

CanCoilBus::CanCoilBus(const CanLinkConfig& config, CanSocket socket, CanSocket monitor_socket)
    : packer_(config),
      supervisor_(config),
      socket_(std::move(socket)),
      monitor_socket_(std::move(monitor_socket)),
      load_(config.nominal_bitrate_bps, config.data_bitrate_bps),
      bus_load_limit_(config.bus_load_limit),
      controller_node_id_(config.controller_node_id),
      controller_heartbeat_period_ns_(std::llround(config.controller_heartbeat_period_s * 1e9)) {
  for (std::size_t i = 0; i < config.node_ids.size() && i < node_ids_.size(); ++i) node_ids_[i] = config.node_ids[i];
}

hal::WriteResult CanCoilBus::note(SendStatus s) {
  switch (s) {
    case SendStatus::kOk:
      interface_down_ = false;
      return hal::WriteResult::kOk;
    case SendStatus::kQueueFull:
      ++supervisor_.report().tx_queue_full;
      return supervisor_.report().bus_off ? hal::WriteResult::kBusOff : hal::WriteResult::kQueueFull;
    case SendStatus::kInterfaceDown:
      interface_down_ = true;
      return hal::WriteResult::kInterfaceDown;
    case SendStatus::kError:
      return hal::WriteResult::kError;
  }
  return hal::WriteResult::kError;
}

hal::WriteResult CanCoilBus::send_cycle(const CycleFrames& frames) {
  hal::WriteResult worst = hal::WriteResult::kOk;
  for (int i = 0; i < frames.count; ++i) {
    const hal::WriteResult r = note(socket_.send(frames.frames[static_cast<std::size_t>(i)]));
    if (r == hal::WriteResult::kInterfaceDown) return r;  // nothing else will get through this cycle
    if (r != hal::WriteResult::kOk) worst = r;
  }
  return worst;
}

hal::WriteResult CanCoilBus::write_currents(const control::CoilVector& current_a) {
  const std::uint64_t clamped_before = packer_.clamped();
  if (!packer_.pack(current_a, cycle_)) {
    ++tx_.rejected_inputs;
    return hal::WriteResult::kError;
  }
  tx_.clamped_currents += packer_.clamped() - clamped_before;
  ++tx_.cycles;
  return send_cycle(cycle_);
}

hal::WriteResult CanCoilBus::write_safe_state() {
  packer_.pack_zero(cycle_);
  supervisor_.cancel_start();
  const hal::WriteResult zero = send_cycle(cycle_);
  const hal::WriteResult stop = send_nmt(NmtCommand::kStop, kNmtAllNodes);
  return zero != hal::WriteResult::kOk ? zero : stop;
}

void CanCoilBus::report_state(hal::ControllerState state) {
  switch (state) {
    case hal::ControllerState::kStarting: controller_state_ = NodeState::kPreOperational; return;
    case hal::ControllerState::kOperational: controller_state_ = NodeState::kOperational; return;
    case hal::ControllerState::kStopped: controller_state_ = NodeState::kStopped; return;
  }
}

hal::WriteResult CanCoilBus::send_nmt(NmtCommand command, std::uint8_t node_id) {
  ++tx_.nmt_commands;
  return note(socket_.send(encode(Nmt{command, node_id})));
}

hal::WriteResult CanCoilBus::start_nodes() {
  supervisor_.expect_start();
  return send_nmt(NmtCommand::kStart, kNmtAllNodes);
}

void CanCoilBus::request_reset() {
  supervisor_.expect_restart();
  supervisor_.expect_start();
  send_nmt(NmtCommand::kResetNode, kNmtAllNodes);
}

void CanCoilBus::measure_bus_load() {
  // Every frame on the interface, the controller's own among them (the monitor is another socket, so the
  // kernel loops them back to it), on the kernel's receive stamps: a stall of this thread does not crowd
  // the frames it missed into one window.
  Received in;
  for (int i = 0; i < kMaxFramesPerPoll; ++i) {
    const RecvStatus s = monitor_socket_.receive(in);
    if (s != RecvStatus::kFrame && s != RecvStatus::kForeignFrame) {
      if (s == RecvStatus::kBusEvent) continue;
      break;
    }
    newest_monitor_stamp_ns_ = std::max(newest_monitor_stamp_ns_, in.kernel_timestamp_ns);
    load_.on_frame(in.frame, in.extended_id, in.kernel_timestamp_ns);
  }
  // The window ends at the newest frame seen; the controller's own SYNC moves it on every cycle.
  hal::DriverReport& report = supervisor_.report();
  report.bus_load = load_.load(newest_monitor_stamp_ns_);
  report.bus_load_peak = load_.peak();
  report.bus_overloaded = report.bus_load >= bus_load_limit_;
}

const hal::DriverReport& CanCoilBus::poll(std::int64_t now_ns) {
  Received in;
  for (int i = 0; i < kMaxFramesPerPoll; ++i) {
    const RecvStatus s = socket_.receive(in);
    if (s == RecvStatus::kEmpty) break;
    if (s == RecvStatus::kInterfaceDown) {
      interface_down_ = true;
      break;
    }
    if (s == RecvStatus::kError) break;
    if (s == RecvStatus::kBusEvent) {
      supervisor_.on_bus_event(in.bus_event);
    } else if (s == RecvStatus::kForeignFrame) {
      supervisor_.on_foreign_frame();
    } else {
      // Supervision runs on the caller's clock: the kernel stamp is CLOCK_REALTIME, the loop's is not.
      last_kernel_rx_ns_ = in.kernel_timestamp_ns;
      supervisor_.on_frame(in.frame, now_ns);
    }
  }
  if (now_ns >= next_link_check_ns_) {
    next_link_check_ns_ = now_ns + kLinkCheckPeriodNs;
    if (!socket_.interface_up()) interface_down_ = true;
  }
  if (!controller_heartbeat_scheduled_ || now_ns >= next_controller_heartbeat_ns_) {
    // A fixed schedule: re-anchoring on the sending cycle would add up to a loop period to every
    // heartbeat period. A stall longer than a period starts a new schedule instead of a burst.
    const bool stalled = controller_heartbeat_scheduled_ &&
                         now_ns - next_controller_heartbeat_ns_ >= controller_heartbeat_period_ns_;
    next_controller_heartbeat_ns_ =
        (controller_heartbeat_scheduled_ && !stalled ? next_controller_heartbeat_ns_ : now_ns) +
        controller_heartbeat_period_ns_;
    controller_heartbeat_scheduled_ = true;
    const Heartbeat hb{controller_node_id_, controller_state_, 0, controller_heartbeat_counter_};
    controller_heartbeat_counter_ = e2e_next_counter(controller_heartbeat_counter_);
    ++tx_.controller_heartbeats;
    note(socket_.send(encode(hb)));
  }
  const std::uint32_t to_start = supervisor_.take_nodes_to_start();
  const std::uint32_t to_reset = supervisor_.take_nodes_to_reset();
  for (std::size_t i = 0; i < node_ids_.size(); ++i) {
    if ((to_start & (1U << i)) != 0) send_nmt(NmtCommand::kStart, node_ids_[i]);
    if ((to_reset & (1U << i)) != 0) send_nmt(NmtCommand::kResetNode, node_ids_[i]);
  }
  measure_bus_load();
  hal::DriverReport& report = supervisor_.report();
  report.interface_down = interface_down_;
  return supervisor_.update(now_ns);
}

}  // namespace ema::drivers::can
