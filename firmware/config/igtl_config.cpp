#include "firmware/config/igtl_config.hpp"

#include "firmware/config/config.hpp"
#include "firmware/config/ipv4_list.hpp"
#include "firmware/config/settings.hpp"

namespace ema::firmware {
namespace {

namespace igtl = settings::igtl;

}  // namespace

void read_igtl(std::optional<Section> s, ControllerConfig& c) {
  c.igtl = IgtlConfig{};
  IgtlConfig& k = c.igtl;
  k.stream_rate_hz = c.kalman.measurement_rate_hz;
  if (!s) return;
  k.present = true;
  k.server = s->choice(igtl::role) == "server";
  k.bind = s->text(igtl::bind);
  if (!is_ipv4(k.bind)) s->fail(igtl::bind, "= \"" + k.bind + "\": not an IPv4 address (e.g. 127.0.0.1, 192.168.1.20)");
  k.port = static_cast<std::uint16_t>(s->integer(igtl::port));
  k.host = s->text(igtl::host);
  if (!is_ipv4(k.host)) s->fail(igtl::host, "= \"" + k.host + "\": not an IPv4 address");
  const std::string peers = s->text(igtl::allowed_peers);
  k.allowed_peers = split_ipv4_list(peers);
  if (k.allowed_peers.empty()) s->fail(igtl::allowed_peers, "= \"" + peers + "\": at least one IPv4 address");
  for (const std::string& p : k.allowed_peers)
    if (!is_ipv4(p)) s->fail(igtl::allowed_peers, "= \"" + peers + "\": '" + p + "' is not an IPv4 address");
  k.message = s->choice(igtl::message);
  k.device = s->text(igtl::device);
  k.element = s->text(igtl::element);
  if (!k.element.empty() && k.message != "tdata")
    s->fail(igtl::element, "= \"" + k.element + "\": only TDATA has elements (message = \"tdata\")");
  const double scale = s->choice(igtl::units) == "mm" ? 1e-3 : 1.0;
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (s->has(igtl::tracker_to_coil)) {
    const auto rows = s->rows(igtl::tracker_to_coil, 4, 4);
    for (std::size_t i = 0; i < 4; ++i) {
      if (rows[i].size() != 4)
        s->fail(igtl::tracker_to_coil, "row " + std::to_string(i) + " has " + std::to_string(rows[i].size()) +
                                           " numbers: a 4x4 matrix has 4 per row");
      for (std::size_t j = 0; j < 4; ++j) m(static_cast<int>(i), static_cast<int>(j)) = rows[i][j];
    }
  }
  if (const auto err = drivers::igtl::make_frame_transform(m, scale, k.frame)) s->fail(igtl::tracker_to_coil, "refused: " + *err);
  k.clock = s->choice(igtl::clock);
  k.reconnect_period_s = s->number(igtl::reconnect_period_s);
  k.stream_rate_hz = s->number_or(igtl::stream_rate_hz, k.stream_rate_hz);
  k.max_message_rate_hz = s->number(igtl::max_message_rate_hz);
  // The limit only ever drops messages: below the stream itself it would drop the tracker's own frames.
  if (k.max_message_rate_hz < 1.5 * c.kalman.measurement_rate_hz)
    s->fail(igtl::max_message_rate_hz, "= " + number_text(k.max_message_rate_hz) + ": allowed at least 1.5 x " +
                                           "estimator.measurement_rate_hz = " +
                                           number_text(1.5 * c.kalman.measurement_rate_hz) +
                                           " (the limit would drop the tracker's own frames)");
  s->finish();
}

}  // namespace ema::firmware
