// ema-monitor's command line.
#pragma once

#include "tools/monitor/web_server.hpp"

#include <cstdint>
#include <string>

namespace ema::monitor {

struct MonitorOptions {
  std::string telemetry_bind = "127.0.0.1";  ///< where the controller's datagrams are received
  std::uint16_t telemetry_port = 47100;      ///< the controller's [telemetry] port
  WebOptions web;
};

/// Parses the command line: exits 0 after --help, 2 on a usage error (a non-loopback page without a
/// token, an unreadable or empty token file, a web root without index.html), naming what was wrong.
MonitorOptions parse_options(int argc, char** argv);

/// The page's files next to the executable (the build tree), else installed under ../share/ema-monitor.
std::string default_web_root();

}  // namespace ema::monitor
