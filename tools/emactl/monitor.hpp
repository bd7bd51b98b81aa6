// emactl monitor: a live decoded view of the bus (rates per message kind, bus load from the frames,
// E2E failures, error frames, the controller's heartbeat). Never sends.
#pragma once

#include "tools/emactl/context.hpp"

namespace ema::tools::emactl {

struct MonitorOptions {
  double refresh_s = 1.0;  ///< [s] between views
  bool once = false;       ///< one view after refresh_s, then exit
};

int run_monitor(const Context& ctx, const MonitorOptions& o);

}  // namespace ema::tools::emactl
