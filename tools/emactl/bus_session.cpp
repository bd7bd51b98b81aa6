#include "tools/emactl/bus_session.hpp"

#include <poll.h>
#include <signal.h>
#include <time.h>

#include <atomic>
#include <cmath>
#include <stdexcept>

namespace ema::tools::emactl {
namespace {

std::atomic<int> g_stop_signal{0};
extern "C" void on_stop(int sig) { g_stop_signal.store(sig); }

std::int64_t clock_ns(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace

void install_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_stop;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a wait in ppoll ends with EINTR at once
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool stop_requested() { return g_stop_signal.load() != 0; }
int stop_signal() { return g_stop_signal.load(); }

BusSession::BusSession(const drivers::can::CanLinkConfig& link, const std::string& interface_name)
    : link_(link), view_(link.controller_node_id, link.current_scale_a_per_count, link.nominal_bitrate_bps,
                         link.data_bitrate_bps) {
  drivers::can::CanSocketOptions o;
  o.interface_name = interface_name;
  o.fd = link.fd;
  o.rx_buffer_bytes = link.rx_buffer_bytes;
  auto r = drivers::can::CanSocket::open(o);
  if (!r.socket) throw std::runtime_error(r.error);
  sock_.emplace(std::move(*r.socket));
  epoch_ns_ = clock_ns(CLOCK_MONOTONIC);
  epoch_realtime_ns_ = clock_ns(CLOCK_REALTIME);
}

double BusSession::now_s() const { return static_cast<double>(clock_ns(CLOCK_MONOTONIC) - epoch_ns_) * 1e-9; }

bool BusSession::pump_until(double t_s, const std::function<void(const drivers::can::Frame&, double)>& on_frame) {
  drivers::can::Received in;
  for (;;) {
    for (;;) {
      const drivers::can::RecvStatus rs = sock_->receive(in);
      if (rs == drivers::can::RecvStatus::kEmpty || rs == drivers::can::RecvStatus::kError) break;
      if (rs == drivers::can::RecvStatus::kInterfaceDown) return false;
      // The kernel's receive stamp is CLOCK_REALTIME: put it on the session's clock.
      const double rx_s = in.kernel_timestamp_ns > 0
                              ? static_cast<double>(in.kernel_timestamp_ns - epoch_realtime_ns_) * 1e-9
                              : now_s();
      if (rs == drivers::can::RecvStatus::kBusEvent) view_.on_error_frame(in.bus_event);
      else if (rs == drivers::can::RecvStatus::kForeignFrame) view_.on_foreign_frame();
      else {
        view_.on_frame(in.frame, rx_s);
        if (on_frame) on_frame(in.frame, rx_s);
      }
    }
    const double left_s = t_s - now_s();
    if (left_s <= 0 || stop_requested()) return true;
    pollfd p{sock_->native_handle(), POLLIN, 0};
    const double wait_s = std::min(left_s, 1.0);
    const timespec ts{static_cast<time_t>(wait_s), static_cast<long>((wait_s - std::floor(wait_s)) * 1e9)};
    ppoll(&p, 1, &ts, nullptr);
  }
}

bool BusSession::send(const drivers::can::Frame& f) {
  if (sock_->send(f) == drivers::can::SendStatus::kOk) return true;
  ++send_failures_;
  return false;
}

}  // namespace ema::tools::emactl
