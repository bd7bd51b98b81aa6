#include "firmware/can_config.hpp"

#include "firmware/config.hpp"

#include <cmath>

namespace ema::firmware {
namespace {

std::string list_text(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(static_cast<long long>(v[i]));
  return s + "]";
}

std::vector<std::uint8_t> node_list(Section& s, const std::string& key, std::size_t min_len, std::size_t max_len) {
  const std::vector<double> v = s.numbers(key, Range::closed(1, 127), min_len, max_len);
  std::vector<std::uint8_t> out;
  for (const double x : v) {
    if (x != std::floor(x)) s.fail(key, "= " + list_text(v) + ": node IDs are integers 1..127");
    out.push_back(static_cast<std::uint8_t>(x));
  }
  return out;
}

}  // namespace

void read_can(std::optional<Section> s, ControllerConfig& c) {
  c.can = CanConfig{};
  if (!s) return;
  CanConfig& k = c.can;
  drivers::can::CanLinkConfig& l = k.link;
  k.present = true;
  const int coils = static_cast<int>(c.actuation.cols());

  l.interface_name = s->string("interface");
  if (l.interface_name.empty() || l.interface_name.size() > 15)
    s->fail("interface", "= \"" + l.interface_name + "\": an interface name of 1..15 characters (e.g. can0, vcan0)");
  l.fd = s->boolean_or("fd", false);
  l.nominal_bitrate_bps = s->number_or("bitrate_bps", 1e6, Range::closed(1e4, 1e6));
  l.data_bitrate_bps = s->number_or("data_bitrate_bps", 5e6, Range::closed(1e6, 8e6));
  l.loop_rate_hz = c.rate_hz;
  l.node_ids = node_list(*s, "node_ids", 1, 16);

  // Coil i is driven by coil_nodes[i], output coil_channels[i] (default: 0, 1, ... per node in order).
  const std::vector<std::uint8_t> coil_nodes =
      node_list(*s, "coil_nodes", static_cast<std::size_t>(coils), static_cast<std::size_t>(coils));
  std::vector<double> channels;
  if (s->has("coil_channels")) {
    channels = s->numbers("coil_channels", Range::closed(0, 15), coil_nodes.size(), coil_nodes.size());
  } else {
    for (std::size_t i = 0; i < coil_nodes.size(); ++i) {
      int used = 0;
      for (std::size_t j = 0; j < i; ++j) used += coil_nodes[j] == coil_nodes[i] ? 1 : 0;
      channels.push_back(used);
    }
  }
  l.coils.clear();
  for (std::size_t i = 0; i < coil_nodes.size(); ++i) {
    if (channels[i] != std::floor(channels[i]))
      s->fail("coil_channels", "= " + list_text(channels) + ": channels are integers 0..15");
    l.coils.push_back({coil_nodes[i], static_cast<std::uint8_t>(channels[i])});
  }

  l.current_scale_a_per_count = s->number_or("current_scale_a_per_count", 0.01, Range::closed(1e-4, 1.0));
  l.controller_node_id = static_cast<std::uint8_t>(s->integer_or("controller_node_id", 0x7F, 1, 127));
  l.controller_heartbeat_period_s = s->number_or("controller_heartbeat_period_s", 0.1, Range::closed(0.01, 10.0));
  l.heartbeat_period_s = s->number_or("heartbeat_period_s", 0.1, Range::closed(0.01, 10.0));
  l.heartbeat_timeout_factor = s->number_or("heartbeat_timeout_factor", 3.0, Range::closed(1.5, 10.0));
  l.status_period_s = s->number_or("status_period_s", 0.02, Range::closed(1e-3, 10.0));
  l.watchdog_cycles = s->integer_or("watchdog_cycles", 3, 1, 100);
  l.e2e_max_delta_counter = static_cast<std::uint8_t>(s->integer_or("e2e_max_delta_counter", 2, 1, 14));
  l.rx_buffer_bytes = s->integer_or("rx_buffer_bytes", 1 << 20, 4096, 1 << 26);

  k.position_bind = s->string_or("position_bind", "127.0.0.1");
  k.position_port = static_cast<std::uint16_t>(s->integer_or("position_port", 47000, 1, 65535));
  k.run_duration_s = s->number_or("run_duration_s", 0.0, Range::closed(0.0, 1e6));
  k.driver_wait_s = s->number_or("driver_wait_s", 1.0, Range::closed(0.01, 60.0));

  if (const auto err = l.validate()) throw ConfigError(s->file_of("interface") + ": [can] refused: " + *err);
  s->finish();
}

}  // namespace ema::firmware
