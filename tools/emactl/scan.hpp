// emactl scan: who is on the bus, in which state, with which error flags and channel readings, and how
// that compares with the configuration (missing, unexpected and duplicated nodes, wrong states, E2E).
#pragma once

#include "tools/emactl/bus_view.hpp"
#include "tools/emactl/context.hpp"

#include <string>
#include <vector>

namespace ema::tools::emactl {

struct ScanOptions {
  double periods = 3.0;  ///< heartbeat periods to listen for
  bool start = false;    ///< send NMT start to the configured nodes (and the controller heartbeat) first
};

/// One finding of a scan against the configuration.
struct ScanFinding {
  std::string kind;  ///< missing, unexpected, duplicate, state, e2e, channel
  int node_id = 0;
  std::string text;
};

/// Compares what was heard in listen_s with the configuration. Pure.
std::vector<ScanFinding> judge_scan(const BusView& view, const drivers::can::CanLinkConfig& link, double listen_s,
                                    bool started);

int run_scan(const Context& ctx, const ScanOptions& o);

}  // namespace ema::tools::emactl
