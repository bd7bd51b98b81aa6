// The arbitration and bit time of a CAN bus, for the emulated driver nodes on vcan, which has neither:
// frames reach the nodes as a bus of the configured bit rates would deliver them. Whenever the bus falls
// idle, the waiting frame with the lowest identifier wins it (frames of one identifier in order) and is
// delivered when its transmission ends; a sender whose frames never win (the controller's SYNC and
// setpoints behind a flood on 0x001) waits, and its queue fills. Frame times are those of the controller's
// bus-load measure (drivers/can/bus_load_monitor.hpp: no stuff bits).
//
// Only what the nodes receive is modelled; their own frames go out at once. A frame arrives at the
// bench's tick that read it from the socket (kTickNs resolution).
#pragma once

#include "drivers/can/frame.hpp"

#include <cstdint>
#include <deque>
#include <map>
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
  /// Frames one identifier may have waiting: a sender's transmit queue (SocketCAN's default txqueuelen
  /// for a CAN interface is 10).
  static constexpr std::size_t kQueueDepth = 10;

  BusArbiter(double nominal_bitrate_bps, double data_bitrate_bps)
      : nominal_bps_(nominal_bitrate_bps), data_bps_(data_bitrate_bps) {}

  /// A frame sent on the bus at now_ns waits for it; refused (counted) when its identifier already has
  /// kQueueDepth waiting.
  void pass(const drivers::can::Frame& f, std::int64_t now_ns);
  /// A babbling node from from_ns to to_ns: a sender that is always waiting (its queue refilled faster
  /// than the bus drains it) with copies of f, bytes 4..7 its frame count (little-endian). Its frames
  /// come out of due() like any other.
  void babble(const drivers::can::Frame& f, std::int64_t from_ns, std::int64_t to_ns);
  /// Appends to out, in bus order, every frame whose transmission has ended by now_ns.
  void due(std::int64_t now_ns, std::vector<drivers::can::Frame>& out);

  const ArbiterCounters& counters() const { return n_; }
  std::size_t waiting() const;
  std::size_t waiting(std::uint32_t id) const;

 private:
  struct Waiting {
    std::int64_t arrival_ns;
    drivers::can::Frame frame;
  };
  double nominal_bps_, data_bps_;
  std::map<std::uint32_t, std::deque<Waiting>> queues_;  // by identifier: the lowest first
  std::int64_t bus_free_ns_ = 0;
  drivers::can::Frame babble_{};
  std::int64_t babble_from_ns_ = 0, babble_to_ns_ = 0;
  ArbiterCounters n_{};
};

}  // namespace ema::bench
