#include "firmware/can/position_wiring.hpp"

#include "drivers/clock_sync/host_clock.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace ema::firmware::can {
namespace {

using drivers::clock_sync::realtime_minus_monotonic_ns;

#ifdef EMA_HAVE_IGTL
drivers::igtl::MessageKind message_kind(const std::string& word) {
  if (word == "position") return drivers::igtl::MessageKind::kPosition;
  if (word == "tdata") return drivers::igtl::MessageKind::kTrackingData;
  return drivers::igtl::MessageKind::kTransform;
}
#endif

}  // namespace

#ifdef EMA_HAVE_IGTL

drivers::igtl::IgtlSourceOptions igtl_options(const ControllerConfig& cfg, std::int64_t epoch_ns) {
  const IgtlConfig& k = cfg.igtl;
  drivers::igtl::IgtlSourceOptions o;
  o.link.role = k.server ? drivers::igtl::LinkRole::kServer : drivers::igtl::LinkRole::kClient;
  o.link.bind_address = k.bind;
  o.link.host = k.host;
  o.link.port = k.port;
  o.link.allowed_peers = k.allowed_peers;
  o.link.reconnect_period_s = k.reconnect_period_s;
  o.link.stream_rate_hz = k.stream_rate_hz;
  o.decoder.kind = message_kind(k.message);
  o.decoder.device = k.device;
  o.decoder.element = k.element;
  o.frame = k.frame;
  o.axes = cfg.axes;
  o.clock = *drivers::clock_sync::parse_clock_mode(k.clock);  // the reader allowed only the three words
  o.loop_epoch_ns = epoch_ns;
  o.realtime_minus_monotonic_ns = realtime_minus_monotonic_ns();
  o.max_message_rate_hz = k.max_message_rate_hz;
  return o;
}
#endif

PositionWiring open_position_source(const ControllerConfig& cfg, std::int64_t epoch_ns) {
  PositionWiring w;
#ifdef EMA_HAVE_IGTL
  if (cfg.can.position_igtl) {
    auto r = drivers::igtl::IgtlPositionSource::create(igtl_options(cfg, epoch_ns));
    if (!r.source) throw std::runtime_error(r.error);
    w.igtl = std::move(r.source);
    return w;
  }
#endif
  drivers::udp::UdpSourceOptions uo;
  uo.bind_address = cfg.can.position_bind;
  uo.port = cfg.can.position_port;
  uo.axes = cfg.axes;
  uo.tracker_to_loop_offset_ns = epoch_ns;  // the loop's clock is CLOCK_MONOTONIC from the epoch
  uo.clock = *drivers::clock_sync::parse_clock_mode(cfg.can.position_clock);
  uo.realtime_minus_monotonic_ns = realtime_minus_monotonic_ns();
  uo.key = cfg.can.position_key;
  uo.allow = cfg.can.position_allow;
  uo.max_age_ns = static_cast<std::int64_t>(std::llround(cfg.can.position_max_age_s * 1e9));
  uo.min_delay_ns = static_cast<std::int64_t>(std::llround(cfg.can.position_min_delay_s * 1e9));
  auto r = drivers::udp::UdpPositionSource::create(uo);
  if (!r.source) throw std::runtime_error(r.error);
  w.udp = std::move(r.source);
  return w;
}

void PositionWiring::print_summary() const {
#ifdef EMA_HAVE_IGTL
  if (!igtl) return;
  const drivers::igtl::IgtlPositionSource& s = *igtl;
  const auto& c = s.counters();
  const auto& l = s.link_counters();
  const hal::PositionSourceStats ps = s.stats();
  const auto u = [](const std::atomic<std::uint64_t>& a) { return static_cast<unsigned long long>(a.load()); };
  std::printf("position                openigtlink %s %s, %llu received, %llu non-finite, %llu rejected\n",
              s.options().link.role == drivers::igtl::LinkRole::kServer ? "server" : "client",
              drivers::igtl::type_name(s.options().decoder.kind), static_cast<unsigned long long>(ps.received),
              static_cast<unsigned long long>(ps.rejected_non_finite),
              static_cast<unsigned long long>(ps.rejected_malformed));
  std::printf("openigtlink rejected    %llu wrong type, %llu wrong device, %llu no element, %llu body size, "
              "%llu crc, %llu version, %llu non-rigid, %llu flood, %llu ring full\n",
              u(c.wrong_type), u(c.wrong_device), u(c.no_element), u(c.wrong_body_size), u(c.wrong_crc),
              u(c.wrong_version), u(c.non_rigid), u(c.flood), u(c.ring_full));
  std::printf("openigtlink link        %llu messages, %llu connections, %llu disconnects, %llu peers refused, "
              "%llu connect failures, %llu untimed, %llu clock steps\n",
              u(c.messages), u(l.connections), u(l.disconnects), u(l.peers_refused), u(l.connect_failures),
              u(c.untimed), u(c.clock_steps));
#endif
}

}  // namespace ema::firmware::can
