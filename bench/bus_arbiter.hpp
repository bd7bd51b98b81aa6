// The arbitration and bit time of a CAN bus, for the emulated driver nodes on vcan, which has neither:
// frames reach the nodes as a bus of the configured bit rates would deliver them. The nodes hear one
// sender, the controller, whose transmit queue is first in, first out (SocketCAN's queue and a CAN
// controller's single transmit buffer keep a sender's order: its SYNC never overtakes its setpoints), and
// optionally a babbling node. Whenever the bus falls idle, the sender whose frame waits with the lowest
// identifier wins it and the frame is delivered when its transmission ends; a queue whose head keeps losing
// waits, and fills. Frame times are those of the controller's bus-load measure
// (drivers/can/bus_load_monitor.hpp: no stuff bits).
//
// Only what the nodes receive is modelled; their own frames go out at once. A frame arrives at the
// bench's tick that read it from the socket (kTickNs resolution).
#pragma once

#include "drivers/can/frame.hpp"

#include <cstdint>
#include <deque>
#include <vector>

namespace ema::bench {

struct ArbiterCounters {
  std::uint64_t passed = 0;     ///< frames offered to the bus
  std::uint64_t delivered = 0;  ///< frames whose transmission ended
  std::uint64_t dropped = 0;    ///< frames refused by a full queue (their sender's write would fail)
  std::uint64_t babbled = 0;    ///< frames of the babbling node that took the bus
  std::int64_t longest_wait_ns = 0;  ///< [ns] the longest a delivered frame waited for the bus
};

class BusArbiter {
 public:
  /// Frames the sender may have waiting: its transmit queue (SocketCAN's default txqueuelen for a CAN
  /// interface is 10); a full queue refuses the newest frame, as the sender's write would fail.
  static constexpr std::size_t kQueueDepth = 10;

  BusArbiter(double nominal_bitrate_bps, double data_bitrate_bps)
      : nominal_bps_(nominal_bitrate_bps), data_bps_(data_bitrate_bps) {}

  /// A frame the sender queued at now_ns waits for the bus behind its earlier ones; refused (counted)
  /// when kQueueDepth already wait.
  void pass(const drivers::can::Frame& f, std::int64_t now_ns);
  /// A babbling node from from_ns to to_ns: a sender that is always waiting (its queue refilled faster
  /// than the bus drains it) with copies of f, bytes 4..7 its frame count (little-endian). Its frames
  /// come out of due() like any other.
  void babble(const drivers::can::Frame& f, std::int64_t from_ns, std::int64_t to_ns);
  /// Appends to out, in bus order, every frame whose transmission has ended by now_ns.
  void due(std::int64_t now_ns, std::vector<drivers::can::Frame>& out);

  const ArbiterCounters& counters() const { return n_; }
  std::size_t waiting() const { return queue_.size(); }

 private:
  struct Waiting {
    std::int64_t arrival_ns;
    drivers::can::Frame frame;
  };
  double nominal_bps_, data_bps_;
  std::deque<Waiting> queue_;  // the sender's, in its order
  std::int64_t bus_free_ns_ = 0;
  drivers::can::Frame babble_{};
  std::int64_t babble_from_ns_ = 0, babble_to_ns_ = 0;
  ArbiterCounters n_{};
};

}  // namespace ema::bench
