#include "tools/emactl/scan.hpp"

#include "tools/emactl/bus_session.hpp"

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <sstream>

namespace ema::tools::emactl {

using namespace drivers::can;

namespace {

const char* state_name(std::optional<NodeState> s) {
  if (!s) return "silent";
  switch (*s) {
    case NodeState::kBootUp: return "boot-up";
    case NodeState::kStopped: return "stopped";
    case NodeState::kOperational: return "operational";
    case NodeState::kPreOperational: return "pre-operational";
  }
  return "?";
}

bool configured(const CanLinkConfig& l, int id) {
  return std::find(l.node_ids.begin(), l.node_ids.end(), id) != l.node_ids.end();
}

std::string hex4(unsigned v) {
  char b[8];
  std::snprintf(b, sizeof b, "0x%04x", v);
  return b;
}

}  // namespace

std::vector<ScanFinding> judge_scan(const BusView& view, const CanLinkConfig& link, double listen_s, bool started) {
  std::vector<ScanFinding> out;
  const double expected_hb = listen_s / link.heartbeat_period_s;
  for (const std::uint8_t id : link.node_ids)
    if (!view.nodes().count(id) || view.nodes().at(id).heartbeats == 0)
    {
      char buf[96];
      std::snprintf(buf, sizeof buf, "node %u: configured, no heartbeat in %.2f s", id, listen_s);
      out.push_back({"missing", id, buf});
    }
  for (const auto& [id, n] : view.nodes()) {
    if (!configured(link, id)) {
      out.push_back({"unexpected", id, "node " + std::to_string(id) + ": on the bus, not in [can] node_ids"});
      continue;
    }
    if (n.heartbeats == 0) continue;
    // One producer never repeats its counter and sends one heartbeat per period; two nodes answering
    // with one ID interleave two counter sequences at twice the rate.
    if (n.heartbeat_repeated > 0 || n.heartbeat_out_of_order > 0 || n.heartbeats > 1.5 * expected_hb + 1) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "node %u: two nodes answer with this ID: %llu heartbeats in %.2f s (one node: %.0f), counter "
                    "repeated %llu times, out of order %llu times",
                    id, static_cast<unsigned long long>(n.heartbeats), listen_s, expected_hb,
                    static_cast<unsigned long long>(n.heartbeat_repeated),
                    static_cast<unsigned long long>(n.heartbeat_out_of_order));
      out.push_back({"duplicate", id, buf});
    }
    const NodeState want = started ? NodeState::kOperational : NodeState::kPreOperational;
    const bool state_ok = n.state == want || (!started && n.state == NodeState::kOperational);
    if (!state_ok || (n.error_flags & ~error_flag::kDeEnergized) != 0)
      out.push_back({"state", id, "node " + std::to_string(id) + ": " + state_name(n.state) + ", error flags " +
                                      hex4(n.error_flags) + "; expected " + state_name(want) + " without errors"});
    if (n.e2e_wrong_crc > 0 || n.wrong_length > 0)
      out.push_back({"e2e", id, "node " + std::to_string(id) + ": " + std::to_string(n.e2e_wrong_crc) +
                                    " frames failed their CRC, " + std::to_string(n.wrong_length) + " malformed"});
    for (std::size_t c = 0; c < link.coils.size(); ++c)
      if (link.coils[c].node_id == id && !n.channels.count(link.coils[c].channel))
        out.push_back({"channel", id, "node " + std::to_string(id) + " ch " + std::to_string(link.coils[c].channel) +
                                          " (coil " + std::to_string(c) + "): no status frame"});
  }
  return out;
}

int run_scan(const Context& ctx, const ScanOptions& o) {
  const CanLinkConfig& link = ctx.cfg.can.link;
  BusSession bus(link, ctx.interface_name);
  const double listen_s = o.periods * link.heartbeat_period_s;
  double t = bus.now_s();
  if (o.start) {
    for (const std::uint8_t id : link.node_ids) bus.send(encode(Nmt{NmtCommand::kStart, id}));
    // Operational drivers expect the controller heartbeat; no setpoints are sent, so nothing is energized.
    std::uint8_t counter = 0;
    const double end = t + listen_s + link.heartbeat_period_s;
    while (t < end && !stop_requested()) {
      bus.send(encode(Heartbeat{link.controller_node_id, NodeState::kOperational, 0, counter}));
      counter = e2e_next_counter(counter);
      bus.pump_until(std::min(end, t + link.controller_heartbeat_period_s));
      t = bus.now_s();
    }
  } else {
    bus.pump_until(t + listen_s);
  }
  if (o.start) for (const std::uint8_t id : link.node_ids) bus.send(encode(Nmt{NmtCommand::kStop, id}));
  const auto findings = judge_scan(bus.view(), link, listen_s, o.start);
  std::ostringstream s;
  if (ctx.json) {
    s << "{\"interface\": " << json_string(ctx.interface_name) << ", \"listen_s\": " << json_number(listen_s)
      << ", \"nodes\": [";
    bool first = true;
    for (const auto& [id, n] : bus.view().nodes()) {
      s << (first ? "" : ", ") << "{\"node_id\": " << int(id) << ", \"configured\": " << (configured(link, id) ? "true" : "false")
        << ", \"state\": " << json_string(state_name(n.state)) << ", \"error_flags\": " << n.error_flags
        << ", \"heartbeats\": " << n.heartbeats << ", \"heartbeat_repeated\": " << n.heartbeat_repeated
        << ", \"e2e_wrong_crc\": " << n.e2e_wrong_crc << ", \"channels\": [";
      bool fc = true;
      for (const auto& [c, ch] : n.channels) {
        s << (fc ? "" : ", ") << "{\"channel\": " << int(c) << ", \"current_a\": " << json_number(ch.current_a)
          << ", \"temperature_c\": " << ch.temperature_c << ", \"supply_v\": " << json_number(ch.supply_v) << "}";
        fc = false;
      }
      s << "]}";
      first = false;
    }
    s << "], \"findings\": [";
    for (std::size_t i = 0; i < findings.size(); ++i)
      s << (i ? ", " : "") << "{\"kind\": " << json_string(findings[i].kind) << ", \"node_id\": " << findings[i].node_id
        << ", \"text\": " << json_string(findings[i].text) << "}";
    s << "], \"pass\": " << (findings.empty() ? "true" : "false") << "}\n";
  } else {
    char buf[200];
    std::snprintf(buf, sizeof buf, "scan of %s for %.2f s (%.0f heartbeat periods)%s\n\n", ctx.interface_name.c_str(),
                  listen_s, o.periods, o.start ? ", nodes started" : "");
    s << buf << "node  cfg  state            flags   hb  e2e_err  channel: current A / temp degC / supply V\n";
    for (const auto& [id, n] : bus.view().nodes()) {
      std::snprintf(buf, sizeof buf, "%4u  %-3s  %-15s  0x%04x %3llu  %7llu ", id, configured(link, id) ? "yes" : "no",
                    state_name(n.state), n.error_flags, static_cast<unsigned long long>(n.heartbeats),
                    static_cast<unsigned long long>(n.e2e_wrong_crc));
      s << buf;
      for (const auto& [c, ch] : n.channels) {
        std::snprintf(buf, sizeof buf, " ch%u: %.2f / %d / %.2f", c, ch.current_a, ch.temperature_c, ch.supply_v);
        s << buf;
      }
      s << "\n";
    }
    s << "\n";
    for (const auto& f : findings) s << "FAIL  " << f.kind << ": " << f.text << "\n";
    s << (findings.empty() ? "pass: every configured node answered once, in the expected state, without errors\n"
                           : "fail: " + std::to_string(findings.size()) + " finding(s) against " + ctx.config_path + "\n");
  }
  std::cout << s.str();
  if (stop_requested()) return exit_status::kInterrupted;
  return findings.empty() ? exit_status::kOk : exit_status::kCheckFailed;
}

}  // namespace ema::tools::emactl
