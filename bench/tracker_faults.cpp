#include "bench/tracker_faults.hpp"

#include <limits>

namespace ema::bench {

bool TrackerFaultInjector::apply(std::int64_t now_ns, drivers::udp::PositionDatagram& d) {
  if (window_at(c_.stop, now_ns)) {
    ++n_.stopped;
    return false;
  }
  if (window_at(c_.nan, now_ns)) {
    for (int k = 0; k < d.axes; ++k)
      d.position_m[static_cast<std::size_t>(k)] = std::numeric_limits<double>::quiet_NaN();
    ++n_.nan;
    return true;
  }
  if (const FaultWindow* w = window_at(c_.offset, now_ns)) {
    d.position_m[0] += w->value;
    ++n_.offset;
  }
  return true;
}

}  // namespace ema::bench
