#include "tools/emactl/energizer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ema::tools::emactl {

using namespace drivers::can;

namespace {

std::string node_state_text(const NodeView& n) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "state 0x%02x, error flags 0x%04x",
                n.state ? static_cast<unsigned>(*n.state) : 0xFFU, static_cast<unsigned>(n.error_flags));
  return buf;
}

}  // namespace

Energizer::Energizer(BusSession& bus, const firmware::ControllerConfig& cfg, const EnergizeLimits& limits)
    : bus_(bus),
      cfg_(cfg),
      limits_(limits),
      packer_(bus.link()),
      command_a_(control::CoilVector::Zero(cfg.actuation.cols())),
      max_commanded_a_(control::CoilVector::Zero(cfg.actuation.cols())),
      period_s_(1.0 / bus.link().loop_rate_hz) {}

Energizer::~Energizer() { stop(); }

double Energizer::coil_limit_a(int j) const { return std::min(limits_.limit_a, cfg_.current_limit_a[j]); }

std::optional<std::string> Energizer::builtin_checks() {
  const TrafficCounters& t = bus_.view().traffic();
  if (stop_requested())
    return std::string(stop_signal() == 15 ? "SIGTERM" : "SIGINT") + " received";
  if (energized_s_ > limits_.max_energized_s) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "energized-time bound: %.2f s energized, bound %.2f s (--max-energized-s)",
                  energized_s_, limits_.max_energized_s);
    return std::string(buf);
  }
  if (t.controller_heartbeats > controller_hb_seen_ || t.sync > sync_seen_) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "another controller on the bus: %llu heartbeat(s) on 0x%03X and %llu SYNC frame(s) not sent by emactl",
                  static_cast<unsigned long long>(t.controller_heartbeats - controller_hb_seen_),
                  static_cast<unsigned>(heartbeat_id(bus_.link().controller_node_id)),
                  static_cast<unsigned long long>(t.sync - sync_seen_));
    return std::string(buf);
  }
  if (t.emcy > emcy_seen_) {
    for (const auto& [id, n] : bus_.view().nodes())
      if (n.last_emcy && n.last_emcy->error_code != emcy_code::kNoError) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "emergency from node %u: code 0x%04X, register 0x%02X, detail %u", id,
                      static_cast<unsigned>(n.last_emcy->error_code), static_cast<unsigned>(n.last_emcy->error_register),
                      static_cast<unsigned>(n.last_emcy->detail));
        return std::string(buf);
      }
  }
  if (started_) {
    for (const std::uint8_t id : bus_.link().node_ids) {
      const auto it = bus_.view().nodes().find(id);
      if (it != bus_.view().nodes().end() && it->second.state && *it->second.state != NodeState::kOperational)
        return "node " + std::to_string(id) + " left operational: " + node_state_text(it->second);
    }
  }
  return std::nullopt;
}

void Energizer::cycle(const control::CoilVector& target_a) {
  const double ramp_step_a = limits_.ramp_a_per_s * period_s_;
  bool energized = false;
  for (int j = 0; j < command_a_.size(); ++j) {
    // Clamp first: the limit only ever reduces a request; a non-finite request is zero.
    const double lim = coil_limit_a(j);
    const double want = std::isfinite(target_a[j]) ? std::clamp(target_a[j], -lim, lim) : 0.0;
    // A change up to step_a at once (the reported step); a larger one ramps at ramp_a_per_s.
    const double delta = want - command_a_[j];
    const bool at_once = std::abs(delta) <= std::max(limits_.step_a, ramp_step_a);
    command_a_[j] = at_once ? want : command_a_[j] + std::copysign(ramp_step_a, delta);
    max_commanded_a_[j] = std::max(max_commanded_a_[j], std::abs(command_a_[j]));
    energized = energized || command_a_[j] != 0.0;
  }
  const double now = bus_.now_s();
  if (next_cycle_s_ == 0.0) next_cycle_s_ = now;
  CycleFrames frames;
  packer_.pack(command_a_, frames);
  for (int k = 0; k < frames.count; ++k) bus_.send(frames.frames[static_cast<std::size_t>(k)]);
  if (now >= next_heartbeat_s_) {
    Heartbeat h{bus_.link().controller_node_id, NodeState::kOperational, 0, hb_counter_};
    hb_counter_ = e2e_next_counter(hb_counter_);
    bus_.send(encode(h));
    next_heartbeat_s_ = now + bus_.link().controller_heartbeat_period_s;
  }
  if (energized) energized_s_ += period_s_;
  next_cycle_s_ += period_s_;
  if (next_cycle_s_ < now) next_cycle_s_ = now + period_s_;  // after a stall: no burst of catch-up cycles
  bus_.pump_until(next_cycle_s_, hook_);
}

std::optional<std::string> Energizer::start() {
  const double hb = bus_.link().controller_heartbeat_period_s;
  const double listen_s = std::max(3.0 * hb, 2.0 * bus_.link().heartbeat_period_s);
  bus_.pump_until(bus_.now_s() + listen_s);
  if (stop_requested()) return std::string("interrupted before energizing");
  const TrafficCounters& t = bus_.view().traffic();
  if (t.controller_heartbeats > 0 || t.sync > 0) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "another controller is on the bus: %llu heartbeat(s) on 0x%03X and %llu SYNC frame(s) in %.2f s; "
                  "stop it before energizing",
                  static_cast<unsigned long long>(t.controller_heartbeats),
                  static_cast<unsigned>(heartbeat_id(bus_.link().controller_node_id)),
                  static_cast<unsigned long long>(t.sync), listen_s);
    return std::string(buf);
  }
  for (const std::uint8_t id : bus_.link().node_ids) {
    const auto it = bus_.view().nodes().find(id);
    if (it == bus_.view().nodes().end() || !it->second.state)
      return "node " + std::to_string(id) + " is configured but sent no heartbeat in " + std::to_string(listen_s) + " s";
    const NodeView& n = it->second;
    const std::uint16_t own = error_flag::kOverCurrent | error_flag::kOverTemperature | error_flag::kSupplyUnderVoltage |
                              error_flag::kSupplyOverVoltage | error_flag::kInternal;
    if (n.error_flags & own) return "node " + std::to_string(id) + " reports a fault of its own: " + node_state_text(n);
    // One producer never repeats a heartbeat counter: two nodes set to one ID would both follow its setpoints.
    if (n.heartbeat_repeated > 0 || n.heartbeat_out_of_order > 0)
      return "node " + std::to_string(id) + ": two nodes answer with this ID (heartbeat counter repeated " +
             std::to_string(n.heartbeat_repeated) + " times, out of order " + std::to_string(n.heartbeat_out_of_order) +
             " times); see emactl scan";
  }
  // Nodes latched by a controller that went away (an earlier command killed, a controller stopped): reset.
  // From here on nodes may change state: stop() must leave them de-energized and stopped.
  sent_ = true;
  for (const std::uint8_t id : bus_.link().node_ids) {
    const NodeView& n = bus_.view().nodes().at(id);
    const std::uint16_t lost = error_flag::kWatchdogExpired | error_flag::kControllerHeartbeatLost;
    if (*n.state == NodeState::kStopped && (n.error_flags & lost)) bus_.send(encode(Nmt{NmtCommand::kResetNode, id}));
  }
  controller_hb_seen_ = t.controller_heartbeats;
  sync_seen_ = t.sync;
  emcy_seen_ = t.emcy;
  const control::CoilVector zero = control::CoilVector::Zero(command_a_.size());
  const double deadline = bus_.now_s() + 3.0 * bus_.link().heartbeat_period_s + 0.5;
  double next_start_s = 0.0;
  for (;;) {
    bool all = true;
    for (const std::uint8_t id : bus_.link().node_ids) {
      const NodeView& n = bus_.view().nodes().at(id);
      if (n.state != NodeState::kOperational) all = false;
    }
    if (all) break;
    if (bus_.now_s() > deadline || stop_requested()) {
      std::string which;
      for (const std::uint8_t id : bus_.link().node_ids) {
        const NodeView& n = bus_.view().nodes().at(id);
        if (n.state != NodeState::kOperational) which += " node " + std::to_string(id) + " (" + node_state_text(n) + ")";
      }
      return "nodes did not become operational after NMT start:" + which;
    }
    if (bus_.now_s() >= next_start_s) {
      // Until each reports operational: a node that answered boot-up after a reset needs its start again.
      for (const std::uint8_t id : bus_.link().node_ids) bus_.send(encode(Nmt{NmtCommand::kStart, id}));
      next_start_s = bus_.now_s() + bus_.link().heartbeat_period_s;
    }
    cycle(zero);
    // An emergency "error reset" (0x0000) follows a node reset; only real emergencies count later.
    emcy_seen_ = bus_.view().traffic().emcy;
  }
  started_ = true;
  if (auto f = builtin_checks()) return f;
  return std::nullopt;
}

HoldOutcome Energizer::hold(const control::CoilVector& target_a, double duration_s,
                            const std::function<std::optional<std::string>()>& check) {
  if (stopped_) return {false, true, "the energizer has stopped"};
  const int cycles = std::max(1, static_cast<int>(std::lround(duration_s / period_s_)));
  for (int k = 0; k < cycles; ++k) {
    if (std::optional<std::string> f = builtin_checks()) {
      stop();
      return {false, true, *f};
    }
    if (std::optional<std::string> f = check ? check() : std::nullopt) {
      // De-energize at once: this cycle's frames already carry zero (no ramp down).
      command_a_.setZero();
      cycle(control::CoilVector::Zero(command_a_.size()));
      return {false, false, *f};
    }
    cycle(target_a);
  }
  return {};
}

void Energizer::stop() {
  if (stopped_) return;
  stopped_ = true;
  if (!sent_) return;  // refused before anything was sent: the bus is as it was
  // Zero at once: the next frames carry 0 A (no ramp down: the drivers' current loops take it to zero).
  const control::CoilVector zero = control::CoilVector::Zero(command_a_.size());
  command_a_.setZero();
  for (int k = 0; k < 3; ++k) {
    CycleFrames frames;
    packer_.pack(zero, frames);
    for (int i = 0; i < frames.count; ++i) bus_.send(frames.frames[static_cast<std::size_t>(i)]);
    const double until = bus_.now_s() + period_s_;
    // A stop signal must not shorten the zero cycles: wait by the clock, not by pump_until alone.
    while (bus_.now_s() < until) bus_.pump_until(until);
  }
  for (const std::uint8_t id : bus_.link().node_ids) bus_.send(encode(Nmt{NmtCommand::kStop, id}));
}

}  // namespace ema::tools::emactl
