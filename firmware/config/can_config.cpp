#include "firmware/config/can_config.hpp"

#include "firmware/config/config.hpp"
#include "firmware/config/settings.hpp"

#include <cmath>

namespace ema::firmware {
namespace {

namespace can = settings::can;

std::string list_text(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(static_cast<long long>(v[i]));
  return s + "]";
}

std::vector<std::uint8_t> node_list(Section& s, const Setting& key, std::size_t min_len, std::size_t max_len) {
  const std::vector<double> v = s.numbers(key, min_len, max_len);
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

  l.interface_name = s->text(can::interface);
  if (l.interface_name.empty() || l.interface_name.size() > 15)
    s->fail("interface", "= \"" + l.interface_name + "\": an interface name of 1..15 characters (e.g. can0, vcan0)");
  l.fd = s->boolean(can::fd);
  l.nominal_bitrate_bps = s->number(can::bitrate_bps);
  l.data_bitrate_bps = s->number(can::data_bitrate_bps);
  l.loop_rate_hz = c.rate_hz;
  l.node_ids = node_list(*s, can::node_ids, 1, 16);

  // Coil i is driven by coil_nodes[i], output coil_channels[i] (default: 0, 1, ... per node in order).
  const std::vector<std::uint8_t> coil_nodes =
      node_list(*s, can::coil_nodes, static_cast<std::size_t>(coils), static_cast<std::size_t>(coils));
  std::vector<double> channels;
  if (s->has(can::coil_channels)) {
    channels = s->numbers(can::coil_channels, coil_nodes.size(), coil_nodes.size());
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

  l.current_scale_a_per_count = s->number(can::current_scale_a_per_count);
  l.controller_node_id = static_cast<std::uint8_t>(s->integer(can::controller_node_id));
  l.controller_heartbeat_period_s = s->number(can::controller_heartbeat_period_s);
  l.heartbeat_period_s = s->number(can::heartbeat_period_s);
  l.heartbeat_timeout_factor = s->number(can::heartbeat_timeout_factor);
  l.status_period_s = s->number(can::status_period_s);
  l.watchdog_cycles = s->integer(can::watchdog_cycles);
  l.e2e_max_delta_counter = static_cast<std::uint8_t>(s->integer(can::e2e_max_delta_counter));
  l.rx_buffer_bytes = s->integer(can::rx_buffer_bytes);
  l.bus_load_limit = s->number(can::bus_load_limit);

  k.position_bind = s->text(can::position_bind);
  k.position_port = static_cast<std::uint16_t>(s->integer(can::position_port));
  k.position_igtl = s->choice(can::position_source) == "openigtlink";
  k.position_clock = s->choice(can::position_clock);
  k.run_duration_s = s->number(can::run_duration_s);
  k.driver_wait_s = s->number(can::driver_wait_s);

  if (const auto err = l.validate()) throw ConfigError(s->file_of("interface") + ": [can] refused: " + *err);
  s->finish();
}

}  // namespace ema::firmware
