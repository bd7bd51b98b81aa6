#include "tools/emactl/monitor.hpp"

#include "tools/emactl/bus_session.hpp"

#include <cstdio>
#include <iostream>
#include <sstream>

namespace ema::tools::emactl {

namespace {

std::string view_text(const BusSession& bus, const TrafficCounters& t, const TrafficCounters& prev, double dt_s,
                      bool json, const std::map<std::uint8_t, NodeView>& nodes) {
  const auto rate = [&](std::uint64_t now, std::uint64_t before) { return static_cast<double>(now - before) / dt_s; };
  const double load = (t.bus_time_s - prev.bus_time_s) / dt_s;
  std::ostringstream s;
  char buf[200];
  if (json) {
    s << "{\"window_s\": " << json_number(dt_s) << ", \"frames_per_s\": " << json_number(rate(t.frames, prev.frames))
      << ", \"sync_per_s\": " << json_number(rate(t.sync, prev.sync)) << ", \"setpoints_per_s\": "
      << json_number(rate(t.setpoints, prev.setpoints)) << ", \"status_per_s\": " << json_number(rate(t.status, prev.status))
      << ", \"heartbeats_per_s\": " << json_number(rate(t.heartbeats, prev.heartbeats)) << ", \"emcy\": " << t.emcy
      << ", \"bus_load\": " << json_number(load) << ", \"error_frames\": " << t.error_frames
      << ", \"controller_heartbeats\": " << t.controller_heartbeats << ", \"nodes\": [";
    bool first = true;
    for (const auto& [id, n] : nodes) {
      s << (first ? "" : ", ") << "{\"node_id\": " << int(id) << ", \"e2e_wrong_crc\": " << n.e2e_wrong_crc
        << ", \"emergencies\": " << n.emergencies << "}";
      first = false;
    }
    s << "]}\n";
    return s.str();
  }
  std::snprintf(buf, sizeof buf, "%s: %.0f frames/s, bus load %.1f %% (worst-case stuffing, %.0f kbit/s)\n",
                bus.socket().interface_name().c_str(), rate(t.frames, prev.frames), 100.0 * load,
                bus.link().nominal_bitrate_bps / 1e3);
  s << buf;
  std::snprintf(buf, sizeof buf, "  SYNC %.0f/s  setpoints %.0f/s  status %.0f/s  heartbeats %.1f/s  NMT %llu  EMCY %llu  unknown %llu\n",
                rate(t.sync, prev.sync), rate(t.setpoints, prev.setpoints), rate(t.status, prev.status),
                rate(t.heartbeats, prev.heartbeats), static_cast<unsigned long long>(t.nmt),
                static_cast<unsigned long long>(t.emcy), static_cast<unsigned long long>(t.unknown));
  s << buf;
  if (t.last_controller_heartbeat)
    std::snprintf(buf, sizeof buf, "  controller heartbeat: %.1f/s, state 0x%02x, flags 0x%04x\n",
                  rate(t.controller_heartbeats, prev.controller_heartbeats),
                  static_cast<unsigned>(t.last_controller_heartbeat->state), t.last_controller_heartbeat->error_flags);
  else
    std::snprintf(buf, sizeof buf, "  controller heartbeat: none\n");
  s << buf;
  std::snprintf(buf, sizeof buf, "  error frames %llu, foreign frames %llu\n", static_cast<unsigned long long>(t.error_frames),
                static_cast<unsigned long long>(t.foreign_frames));
  s << buf;
  for (const auto& [id, n] : nodes) {
    std::snprintf(buf, sizeof buf, "  node %3u: state 0x%02x flags 0x%04x  E2E CRC failures %llu  emergencies %llu\n", id,
                  n.state ? static_cast<unsigned>(*n.state) : 0xFFU, n.error_flags,
                  static_cast<unsigned long long>(n.e2e_wrong_crc), static_cast<unsigned long long>(n.emergencies));
    s << buf;
  }
  return s.str();
}

}  // namespace

int run_monitor(const Context& ctx, const MonitorOptions& o) {
  BusSession bus(ctx.cfg.can.link, ctx.interface_name);
  TrafficCounters prev = bus.view().traffic();
  double t0 = bus.now_s();
  for (;;) {
    bus.pump_until(t0 + o.refresh_s);
    if (stop_requested()) return exit_status::kInterrupted;
    const double t1 = bus.now_s();
    if (!o.once && !ctx.json) std::cout << "\x1b[2J\x1b[H";  // a refreshing view: clear the terminal
    std::cout << view_text(bus, bus.view().traffic(), prev, t1 - t0, ctx.json, bus.view().nodes()) << std::flush;
    if (o.once) return exit_status::kOk;
    prev = bus.view().traffic();
    t0 = t1;
  }
}

}  // namespace ema::tools::emactl
