// Faults of the emulated tracking computer that reach the controller as well-formed datagrams (right CRC,
// version and sequence), each in its spans of bench time (bench/fault_window.hpp): the position on axis 0
// shifted by the span's value (the robot apparently outside the workspace), or every position NaN (a
// tracker that lost the robot); or no datagram at all (a stream that stops and resumes). Applied to each
// datagram at the instant the bench sends it. A stream stopped or frozen for good is the sensor model's
// own fault (sim_hal/sim_position_sensor.hpp).
#pragma once

#include "bench/fault_window.hpp"
#include "drivers/udp/position_datagram.hpp"

#include <cstdint>

namespace ema::bench {

struct TrackerFaultConfig {
  FaultWindows offset;  ///< axis 0 shifted by the span's value [m]
  FaultWindows nan;     ///< every position NaN
  FaultWindows stop;    ///< nothing sent
};

struct TrackerFaultCounters {
  std::uint64_t offset = 0;   ///< datagrams sent with the shifted position
  std::uint64_t nan = 0;      ///< datagrams sent with NaN positions
  std::uint64_t stopped = 0;  ///< datagrams not sent
};

class TrackerFaultInjector {
 public:
  explicit TrackerFaultInjector(const TrackerFaultConfig& c) : c_(c) {}

  /// Alters d, about to be sent at bench time now_ns, as configured; false when it must not be sent.
  /// A stop wins over NaN, NaN over the offset.
  bool apply(std::int64_t now_ns, drivers::udp::PositionDatagram& d);

  const TrackerFaultCounters& counters() const { return n_; }

 private:
  TrackerFaultConfig c_;
  TrackerFaultCounters n_{};
};

}  // namespace ema::bench
