// emactl's end of the bus: a SocketCAN socket on the configured interface, what was heard (BusView), the
// time since the command started, and SIGINT / SIGTERM as a flag the command polls every cycle.
// Single-threaded: nothing outlives the command.
#pragma once

#include "drivers/can/can_link_config.hpp"
#include "drivers/can/socketcan.hpp"
#include "tools/emactl/bus_view.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace ema::tools::emactl {

/// Installs SIGINT and SIGTERM handlers (without SA_RESTART, so a wait ends at once) that set a flag.
void install_stop_signals();
/// True once SIGINT or SIGTERM arrived.
bool stop_requested();
/// The signal that asked to stop (0: none).
int stop_signal();

class BusSession {
 public:
  /// Opens interface (fd per the link). Throws std::runtime_error with the socket's message.
  BusSession(const drivers::can::CanLinkConfig& link, const std::string& interface_name);

  /// [s] since the session opened (CLOCK_MONOTONIC).
  double now_s() const;
  /// Reads frames into the view until t_s (session time) or a stop signal; each frame is also given to
  /// on_frame when set. Returns false when the interface went down.
  bool pump_until(double t_s, const std::function<void(const drivers::can::Frame&, double)>& on_frame = {});
  /// Sends a frame; false (and counted) when the queue was full or the interface is down.
  bool send(const drivers::can::Frame& f);

  BusView& view() { return view_; }
  const drivers::can::CanLinkConfig& link() const { return link_; }
  const drivers::can::CanSocket& socket() const { return *sock_; }
  std::uint64_t send_failures() const { return send_failures_; }
  /// [ns] CLOCK_REALTIME at session time 0, so a candump capture joins the command's own times.
  std::int64_t epoch_realtime_ns() const { return epoch_realtime_ns_; }

 private:
  drivers::can::CanLinkConfig link_;
  std::optional<drivers::can::CanSocket> sock_;
  BusView view_;
  std::int64_t epoch_ns_ = 0;
  std::int64_t epoch_realtime_ns_ = 0;
  std::uint64_t send_failures_ = 0;
};

}  // namespace ema::tools::emactl
