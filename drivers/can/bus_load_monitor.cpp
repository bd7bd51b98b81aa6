#include "drivers/can/bus_load_monitor.hpp"

#include "drivers/can/bus_load.hpp"

#include <algorithm>
#include <cmath>

namespace ema::drivers::can {

std::int64_t frame_bus_time_ns(const Frame& f, bool extended_id, double nominal_bitrate_bps,
                               double data_bitrate_bps) {
  const int len = static_cast<int>(f.len);
  if (!f.fd) return std::llround(classic_frame_bits(std::min(len, 8), extended_id, false) * 1e9 / nominal_bitrate_bps);
  const FdFrameBits b = fd_frame_bits(len, extended_id, false);
  return std::llround(b.nominal_phase * 1e9 / nominal_bitrate_bps + b.data_phase * 1e9 / data_bitrate_bps);
}

BusLoadMonitor::BusLoadMonitor(double nominal_bitrate_bps, double data_bitrate_bps, std::int64_t window_ns)
    : nominal_bps_(nominal_bitrate_bps), data_bps_(data_bitrate_bps), window_ns_(window_ns) {}

void BusLoadMonitor::evict_before(std::int64_t t_ns) {
  while (size_ > 0 && ring_[head_].stamp_ns < t_ns) {
    busy_ns_ -= ring_[head_].busy_ns;
    head_ = (head_ + 1) % kCapacity;
    --size_;
  }
}

void BusLoadMonitor::on_frame(const Frame& f, bool extended_id, std::int64_t stamp_ns) {
  ++frames_;
  evict_before(stamp_ns - window_ns_);
  if (size_ == kCapacity) {
    // More frames in a window than any bus carries: the oldest goes, the load stays at least this high.
    ++overflowed_;
    busy_ns_ -= ring_[head_].busy_ns;
    head_ = (head_ + 1) % kCapacity;
    --size_;
  }
  const Entry e{stamp_ns, frame_bus_time_ns(f, extended_id, nominal_bps_, data_bps_)};
  ring_[(head_ + size_) % kCapacity] = e;
  ++size_;
  busy_ns_ += e.busy_ns;
}

double BusLoadMonitor::load(std::int64_t now_stamp_ns) {
  evict_before(now_stamp_ns - window_ns_);
  const double l = static_cast<double>(busy_ns_) / static_cast<double>(window_ns_);
  peak_ = std::max(peak_, l);
  return l;
}

}  // namespace ema::drivers::can
