#include "drivers/can/bus_load.hpp"

#include "drivers/can/protocol.hpp"

#include <cstdio>

namespace ema::drivers::can {

namespace {

double classic_time_s(int len, double bitrate_bps) {
  return static_cast<double>(classic_frame_bits(len, false, true)) / bitrate_bps;
}

double fd_time_s(int len, const BusLoadInput& in) {
  const FdFrameBits b = fd_frame_bits(len, false, true);
  return static_cast<double>(b.nominal_phase) / in.nominal_bitrate_bps +
         static_cast<double>(b.data_phase) / in.data_bitrate_bps;
}

BusLoadLine line(const char* name, double frames_per_s, double frame_time_s) {
  return BusLoadLine{name, frames_per_s, frame_time_s, frames_per_s * frame_time_s};
}

}  // namespace

BusLoad compute_bus_load(const BusLoadInput& in) {
  BusLoad out;
  const double br = in.nominal_bitrate_bps;
  if (in.fd) {
    out.lines[0] = line("setpoints (1 FD frame)", in.loop_rate_hz, fd_time_s(kLenSetpointFd, in));
  } else {
    const int groups = (in.coil_count + kCoilsPerGroup - 1) / kCoilsPerGroup;
    out.lines[0] = line("setpoints (classic)", in.loop_rate_hz * groups, classic_time_s(kLenSetpointGroup, br));
  }
  out.lines[1] = line("SYNC", in.loop_rate_hz, classic_time_s(kLenSync, br));
  out.lines[2] = line("status", in.coil_count / in.status_period_s, classic_time_s(kLenStatus, br));
  out.lines[3] = line("driver heartbeats", in.node_count / in.heartbeat_period_s,
                      classic_time_s(kLenHeartbeat, br));
  out.lines[4] = line("controller heartbeat", 1.0 / in.controller_heartbeat_period_s,
                      classic_time_s(kLenHeartbeat, br));
  for (const BusLoadLine& l : out.lines) out.total += l.load;
  return out;
}

std::optional<std::string> check_bus_load(const BusLoadInput& in, double limit) {
  const BusLoad load = compute_bus_load(in);
  if (load.total <= limit) return std::nullopt;
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "worst-case bus load %.1f %% exceeds the %.0f %% limit: %d coils, %d nodes, %.0f Hz loop, "
                "%s at %.0f kbit/s%s, status every %.0f ms, heartbeat every %.0f ms; setpoints alone take "
                "%.1f %% (use CAN FD, fewer coils or a lower loop rate)",
                100.0 * load.total, 100.0 * limit, in.coil_count, in.node_count, in.loop_rate_hz,
                in.fd ? "CAN FD" : "classic CAN", in.nominal_bitrate_bps / 1e3,
                in.fd ? (" / " + std::to_string(static_cast<int>(in.data_bitrate_bps / 1e3)) + " kbit/s data")
                            .c_str()
                      : "",
                in.status_period_s * 1e3, in.heartbeat_period_s * 1e3, 100.0 * load.lines[0].load);
  return std::string(buf);
}

std::string format_bus_load(const BusLoadInput& in, const BusLoad& load) {
  std::string out;
  char buf[200];
  std::snprintf(buf, sizeof buf, "%d coils, %d nodes, %.0f Hz, %s %.0f kbit/s", in.coil_count, in.node_count,
                in.loop_rate_hz, in.fd ? "CAN FD" : "classic", in.nominal_bitrate_bps / 1e3);
  out += buf;
  if (in.fd) {
    std::snprintf(buf, sizeof buf, " / %.0f kbit/s data", in.data_bitrate_bps / 1e3);
    out += buf;
  }
  out += "\n";
  for (const BusLoadLine& l : load.lines) {
    std::snprintf(buf, sizeof buf, "  %-24s %8.1f frames/s x %6.1f us = %5.2f %%\n", l.name, l.frames_per_s,
                  l.frame_time_s * 1e6, 100.0 * l.load);
    out += buf;
  }
  std::snprintf(buf, sizeof buf, "  %-24s %43.2f %%%s\n", "total (worst case)", 100.0 * load.total,
                load.total > kMaxBusLoad ? "  REFUSED (> 70 %)" : "");
  out += buf;
  return out;
}

}  // namespace ema::drivers::can
