// Faults of the emulated tracking computer that reach the controller as well-formed datagrams (right CRC,
// version and sequence): from a given bench time on, the position on axis 0 shifted by a fixed offset
// (the robot apparently outside the workspace), or every position NaN (a tracker that lost the robot).
// Applied to each datagram at the instant the bench sends it. A stopped or frozen stream is the sensor
// model's own fault (sim_hal/sim_position_sensor.hpp).
#pragma once

#include "drivers/udp/position_datagram.hpp"

#include <cstdint>
#include <limits>

namespace ema::bench {

inline constexpr std::int64_t kNeverNs = std::numeric_limits<std::int64_t>::max();

struct TrackerFaultConfig {
  std::int64_t offset_from_ns = kNeverNs;  ///< [ns] bench time from which axis 0 is shifted
  double offset_m = 0.0;                   ///< [m] the shift
  std::int64_t nan_from_ns = kNeverNs;     ///< [ns] bench time from which every position is NaN
};

struct TrackerFaultCounters {
  std::uint64_t offset = 0;  ///< datagrams sent with the shifted position
  std::uint64_t nan = 0;     ///< datagrams sent with NaN positions
};

class TrackerFaultInjector {
 public:
  explicit TrackerFaultInjector(const TrackerFaultConfig& c) : c_(c) {}

  /// Alters d, about to be sent at bench time now_ns, as configured. NaN wins over the offset.
  void apply(std::int64_t now_ns, drivers::udp::PositionDatagram& d);

  const TrackerFaultCounters& counters() const { return n_; }

 private:
  TrackerFaultConfig c_;
  TrackerFaultCounters n_{};
};

}  // namespace ema::bench
