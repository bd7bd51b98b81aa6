// The bus load the controller measures from every frame on its interface (docs/can-protocol.md, Measured
// load): a flood or a babbling node takes the bus from the SYNC and the setpoints.
//
// Each frame counts for its shortest possible time on the bus (the frame lengths of bus_load.hpp without
// stuff bits) at its kernel receive time stamp, so the figure is a lower bound of the load the bus really
// carried: a fault on it is never a false alarm of the arithmetic. The load is the bus time of the frames
// stamped within the last window, divided by the window.
#pragma once

#include "drivers/can/frame.hpp"

#include <array>
#include <cstdint>

namespace ema::drivers::can {

inline constexpr std::int64_t kBusLoadWindowNs = 20'000'000;  ///< [ns] the window the load is measured over

/// [ns] shortest time a frame occupies a bus at these bit rates: no stuff bits; an FD frame's data phase
/// at the data bit rate (the protocol's FD frames switch the bit rate).
std::int64_t frame_bus_time_ns(const Frame& f, bool extended_id, double nominal_bitrate_bps,
                               double data_bitrate_bps);

class BusLoadMonitor {
 public:
  /// Frames kept in the window: at 1 Mbit/s a bus carries at most about 21 frames per ms (0-byte classic
  /// frames, 47 bits with intermission), 420 in 20 ms; beyond the capacity the window saturates (load()
  /// then reports at least what the kept frames prove).
  static constexpr std::size_t kCapacity = 2048;

  BusLoadMonitor(double nominal_bitrate_bps, double data_bitrate_bps, std::int64_t window_ns = kBusLoadWindowNs);

  /// One frame seen on the bus at stamp_ns (any clock, non-decreasing within a few ms: the kernel's
  /// receive stamps). Does not allocate.
  void on_frame(const Frame& f, bool extended_id, std::int64_t stamp_ns);

  /// [fraction of bus time] load over the window ending at the newest frame's stamp, as of now_stamp_ns
  /// (frames older than now_stamp_ns - window are out of it). Does not allocate.
  double load(std::int64_t now_stamp_ns);

  /// [fraction] the highest load() returned.
  double peak() const { return peak_; }
  std::uint64_t frames() const { return frames_; }
  /// Frames that pushed the oldest one out before the window did (more than kCapacity in a window).
  std::uint64_t overflowed() const { return overflowed_; }
  std::int64_t window_ns() const { return window_ns_; }

 private:
  struct Entry {
    std::int64_t stamp_ns = 0;
    std::int64_t busy_ns = 0;
  };
  void evict_before(std::int64_t t_ns);

  double nominal_bps_, data_bps_;
  std::int64_t window_ns_;
  std::array<Entry, kCapacity> ring_{};
  std::size_t head_ = 0, size_ = 0;  // oldest at head_
  std::int64_t busy_ns_ = 0;         // sum over the kept frames
  double peak_ = 0.0;
  std::uint64_t frames_ = 0, overflowed_ = 0;
};

}  // namespace ema::drivers::can
