// ema-monitor: the live view of a running controller. Receives the telemetry stream (docs/telemetry.md)
// over UDP, serves one page that plots it, and pushes every datagram to the page over a WebSocket.
// Read-only: nothing it serves can command the coils.
#include "tools/monitor/datagram_json.hpp"
#include "tools/monitor/monitor_options.hpp"
#include "tools/monitor/stream_receiver.hpp"
#include "tools/monitor/web_server.hpp"

#include <csignal>
#include <cstdio>
#include <ctime>

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

double monotonic_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

constexpr double kSilenceS = 1.0;        // no datagram for this long: the page says the stream stopped
constexpr double kStatusPeriodS = 0.25;  // the page's status line (and /status.json) this often

}  // namespace

int main(int argc, char** argv) {
  namespace mon = ema::monitor;
  const mon::MonitorOptions o = mon::parse_options(argc, argv);  // exits 0 after --help, 2 on a usage error
  auto rr = mon::StreamReceiver::create(o.telemetry_bind, o.telemetry_port);
  if (!rr.receiver) {
    std::fprintf(stderr, "ema-monitor: %s\n", rr.error.c_str());
    return 1;
  }
  auto wr = mon::WebServer::create(o.web);
  if (!wr.server) {
    std::fprintf(stderr, "ema-monitor: %s\n", wr.error.c_str());
    return 1;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::printf("ema-monitor: page http://%s:%u/%s, telemetry from udp %s:%u, files %s\n", o.web.bind_address.c_str(),
              static_cast<unsigned>(wr.server->port()), o.web.token ? "?token=..." : "", o.telemetry_bind.c_str(),
              static_cast<unsigned>(o.telemetry_port), o.web.web_root.c_str());
  std::fflush(stdout);

  mon::StreamCounters counters;
  mon::StreamTracker tracker;
  std::array<std::uint8_t, 2048> buf{};
  double last_accepted_s = -1e9, last_status_s = -1e9, last_restart_s = -1e9;
  while (g_stop == 0) {
    if (const auto n = rr.receiver->receive(buf, 50)) {
      ++counters.datagrams;
      const auto d = ema::drivers::telemetry::decode(std::span<const std::uint8_t>(buf.data(), *n));
      if (!d.ok()) {
        ++counters.rejected[static_cast<std::size_t>(d.error)];
      } else {
        ++counters.accepted;
        bool stale = false;
        const mon::SessionChange change = tracker.on_header(d.header, counters, stale);
        if (change == mon::SessionChange::kRestarted) last_restart_s = monotonic_s();
        last_accepted_s = monotonic_s();
        if (!stale) wr.server->broadcast(mon::to_json(d));
      }
    }
    const double now = monotonic_s();
    if (now - last_status_s >= kStatusPeriodS) {
      last_status_s = now;
      const double silence = now - last_accepted_s;
      const std::string status = mon::status_json(counters, counters.accepted > 0 && silence < kSilenceS,
                                                  counters.accepted > 0 ? silence : -1.0,
                                                  now - last_restart_s < 10.0, wr.server->clients());
      wr.server->set_status(status);
      wr.server->broadcast(status);
    }
  }
  std::printf("ema-monitor: stopped; %llu datagrams, %llu accepted, %llu lost, %llu sessions\n",
              static_cast<unsigned long long>(counters.datagrams), static_cast<unsigned long long>(counters.accepted),
              static_cast<unsigned long long>(counters.lost), static_cast<unsigned long long>(counters.sessions));
  return 0;
}
