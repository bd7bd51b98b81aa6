#include "drivers/can/can_link_config.hpp"

#include "drivers/can/protocol.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace ema::drivers::can {

namespace {

std::string num(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::optional<std::string> range(const char* field, double value, double lo, double hi, const char* unit = "") {
  if (std::isfinite(value) && value >= lo && value <= hi) return std::nullopt;
  return std::string("can link: ") + field + " = " + num(value) + unit + " is outside the allowed range [" +
         num(lo) + ", " + num(hi) + "]" + unit;
}

bool valid_fd_bitrate(double bps) { return bps >= 1e6 && bps <= 8e6; }

}  // namespace

BusLoadInput CanLinkConfig::bus_load_input() const {
  BusLoadInput in;
  in.coil_count = static_cast<int>(coils.size());
  in.node_count = static_cast<int>(node_ids.size());
  in.loop_rate_hz = loop_rate_hz;
  in.heartbeat_period_s = heartbeat_period_s;
  in.controller_heartbeat_period_s = controller_heartbeat_period_s;
  in.status_period_s = status_period_s;
  in.fd = fd;
  in.nominal_bitrate_bps = nominal_bitrate_bps;
  in.data_bitrate_bps = data_bitrate_bps;
  return in;
}

std::optional<std::string> CanLinkConfig::validate() const {
  if (interface_name.empty() || interface_name.size() >= 16) {
    return "can link: interface_name = \"" + interface_name + "\" must have 1..15 characters";
  }
  if (auto e = range("nominal_bitrate_bps", nominal_bitrate_bps, 10e3, 1e6, " bit/s")) return e;
  if (fd && !valid_fd_bitrate(data_bitrate_bps)) return range("data_bitrate_bps", data_bitrate_bps, 1e6, 8e6, " bit/s");
  if (fd && data_bitrate_bps < nominal_bitrate_bps) {
    return "can link: data_bitrate_bps = " + num(data_bitrate_bps) + " is below nominal_bitrate_bps = " +
           num(nominal_bitrate_bps);
  }
  if (auto e = range("loop_rate_hz", loop_rate_hz, 1.0, 10e3, " Hz")) return e;
  if (auto e = range("node_ids (count)", static_cast<double>(node_ids.size()), 1, 16)) return e;
  for (std::size_t i = 0; i < node_ids.size(); ++i) {
    const std::string field = "node_ids[" + std::to_string(i) + "]";
    if (auto e = range(field.c_str(), node_ids[i], kMinNodeId, kMaxNodeId)) return e;
    for (std::size_t j = 0; j < i; ++j) {
      if (node_ids[j] == node_ids[i]) {
        return "can link: " + field + " = " + std::to_string(node_ids[i]) + " repeats node_ids[" +
               std::to_string(j) + "]";
      }
    }
    if (node_ids[i] == controller_node_id) {
      return "can link: " + field + " = " + std::to_string(node_ids[i]) + " equals controller_node_id";
    }
  }
  if (auto e = range("controller_node_id", controller_node_id, kMinNodeId, kMaxNodeId)) return e;
  if (auto e = range("coils (count)", static_cast<double>(coils.size()), 1, kMaxCoils)) return e;
  for (std::size_t k = 0; k < coils.size(); ++k) {
    const std::string field = "coils[" + std::to_string(k) + "]";
    bool known = false;
    for (const std::uint8_t n : node_ids) known = known || n == coils[k].node_id;
    if (!known) {
      return "can link: " + field + ".node_id = " + std::to_string(coils[k].node_id) +
             " is not one of node_ids";
    }
    if (auto e = range((field + ".channel").c_str(), coils[k].channel, 0, 15)) return e;
    for (std::size_t j = 0; j < k; ++j) {
      if (coils[j].node_id == coils[k].node_id && coils[j].channel == coils[k].channel) {
        return "can link: " + field + " = (node " + std::to_string(coils[k].node_id) + ", channel " +
               std::to_string(coils[k].channel) + ") repeats coils[" + std::to_string(j) + "]";
      }
    }
  }
  if (auto e = range("current_scale_a_per_count", current_scale_a_per_count, 1e-4, 1.0, " A/count")) return e;
  if (auto e = range("controller_heartbeat_period_s", controller_heartbeat_period_s, 0.01, 10.0, " s")) return e;
  if (auto e = range("heartbeat_period_s", heartbeat_period_s, 0.01, 10.0, " s")) return e;
  if (auto e = range("heartbeat_timeout_factor", heartbeat_timeout_factor, 1.5, 10.0)) return e;
  if (auto e = range("status_period_s", status_period_s, 0.001, 10.0, " s")) return e;
  if (auto e = range("watchdog_cycles", watchdog_cycles, 1, 100)) return e;
  if (auto e = range("e2e_max_delta_counter", e2e_max_delta_counter, 1, 14)) return e;
  if (auto e = range("rx_buffer_bytes", rx_buffer_bytes, 4096, 64 << 20, " bytes")) return e;
  if (auto e = range("bus_load_limit", bus_load_limit, 0.75, 1.0)) return e;
  return check_bus_load(bus_load_input());
}

}  // namespace ema::drivers::can
