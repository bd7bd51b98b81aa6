#include "firmware/config/can_config.hpp"

#include "drivers/udp/position_key_file.hpp"
#include "drivers/udp/udp_position_source.hpp"
#include "firmware/config/config.hpp"
#include "firmware/config/ipv4_list.hpp"
#include "firmware/config/settings.hpp"

#include <arpa/inet.h>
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

// The position stream's key, allow-list and replay window, and the rule that an unauthenticated stream
// is received on loopback only.
void read_position_security(Section& s, CanConfig& k) {
  const std::string key_file = s.text(can::position_key_file);
  if (!key_file.empty()) {
    k.position_key_file = key_file;
    // Relative to the file that names it, as an include is.
    const std::string from = s.source_path(can::position_key_file.key);
    if (key_file.front() != '/' && from.find('/') != std::string::npos)
      k.position_key_file = from.substr(0, from.rfind('/') + 1) + key_file;
    auto r = drivers::udp::load_key_file(k.position_key_file);
    if (!r.key) s.fail(can::position_key_file, "= \"" + key_file + "\": " + r.error);
    k.position_key = std::move(r.key);
  }
  const std::string allow = s.text(can::position_allow);
  k.position_allow = split_ipv4_list(allow);
  for (const std::string& a : k.position_allow)
    if (!is_ipv4(a)) s.fail(can::position_allow, "= \"" + allow + "\": '" + a + "' is not an IPv4 address");
  if (k.position_allow.size() > drivers::udp::kMaxAllowedSenders)
    s.fail(can::position_allow, "= \"" + allow + "\": " + std::to_string(k.position_allow.size()) +
                                    " addresses, at most " + std::to_string(drivers::udp::kMaxAllowedSenders));
  k.position_max_age_s = s.number(can::position_max_age_s);
  if (k.position_igtl) return;  // the datagram's socket is not opened
  in_addr a{};
  if (::inet_pton(AF_INET, k.position_bind.c_str(), &a) != 1)
    s.fail(can::position_bind, "= \"" + k.position_bind + "\": not an IPv4 address (e.g. 127.0.0.1, 192.168.1.20)");
  if (!k.position_key && (ntohl(a.s_addr) >> 24) != 127)
    s.fail(can::position_bind, "= \"" + k.position_bind + "\": not a loopback address, and no can.position_key_file: " +
                                   "an unauthenticated position stream is received on 127.0.0.0/8 only (give " +
                                   "can.position_key_file, docs/position-datagram.md)");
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
  k.position_min_delay_s = s->number(can::position_min_delay_s);
  if (k.position_min_delay_s > 0.0 && k.position_clock != "estimated")
    s->fail(can::position_min_delay_s, "= " + number_text(k.position_min_delay_s) + ": only with position_clock = "
            "\"estimated\" (\"" + k.position_clock + "\" takes the stamps as they are)");
  read_position_security(*s, k);
  k.run_duration_s = s->number(can::run_duration_s);
  k.driver_wait_s = s->number(can::driver_wait_s);

  if (const auto err = l.validate()) throw ConfigError(s->file_of("interface") + ": [can] refused: " + *err);
  s->finish();
}

}  // namespace ema::firmware
