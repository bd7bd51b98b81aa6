#include "bench/tracker_faults.hpp"

namespace ema::bench {

void TrackerFaultInjector::apply(std::int64_t now_ns, drivers::udp::PositionDatagram& d) {
  if (now_ns >= c_.nan_from_ns) {
    for (int k = 0; k < d.axes; ++k)
      d.position_m[static_cast<std::size_t>(k)] = std::numeric_limits<double>::quiet_NaN();
    ++n_.nan;
    return;
  }
  if (now_ns >= c_.offset_from_ns) {
    d.position_m[0] += c_.offset_m;
    ++n_.offset;
  }
}

}  // namespace ema::bench
