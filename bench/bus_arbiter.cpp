#include "bench/bus_arbiter.hpp"

#include "drivers/can/bus_load_monitor.hpp"

#include <algorithm>
#include <limits>

namespace ema::bench {

void BusArbiter::pass(const drivers::can::Frame& f, std::int64_t now_ns) {
  ++n_.passed;
  if (queue_.size() >= kQueueDepth) {
    ++n_.dropped;
    return;
  }
  queue_.push_back({now_ns, f});
}

void BusArbiter::babble(const drivers::can::Frame& f, std::int64_t from_ns, std::int64_t to_ns) {
  babble_ = f;
  babble_from_ns_ = from_ns;
  babble_to_ns_ = to_ns;
}

void BusArbiter::due(std::int64_t now_ns, std::vector<drivers::can::Frame>& out) {
  constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();
  for (;;) {
    // The bus is next contended when it is free and a sender waits: the sender's head once it is queued,
    // the babbler throughout its window.
    const std::int64_t head_ready = queue_.empty() ? kNever : std::max(bus_free_ns_, queue_.front().arrival_ns);
    const std::int64_t babbler_ready = std::max(bus_free_ns_, babble_from_ns_);
    const bool babbler_contends = babbler_ready < babble_to_ns_;
    const std::int64_t start = std::min(head_ready, babbler_contends ? babbler_ready : kNever);
    if (start == kNever || start > now_ns) return;
    // Of the frames waiting at the start, the lowest identifier wins.
    const bool head_waits = head_ready <= start;
    const bool babbler_wins = babbler_contends && babbler_ready <= start &&
                              (!head_waits || babble_.id < queue_.front().frame.id);
    Waiting w{start, babble_};
    if (!babbler_wins) w = queue_.front();
    const std::int64_t end = start + drivers::can::frame_bus_time_ns(w.frame, false, nominal_bps_, data_bps_);
    if (end > now_ns) return;  // on the bus still; nothing can preempt it
    if (babbler_wins) {
      for (int k = 0; k < 4; ++k)
        w.frame.data[4 + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(n_.babbled >> (8 * k));
      ++n_.babbled;
    } else {
      queue_.pop_front();
      ++n_.delivered;
      n_.longest_wait_ns = std::max(n_.longest_wait_ns, start - w.arrival_ns);
    }
    bus_free_ns_ = end;
    out.push_back(w.frame);
  }
}

}  // namespace ema::bench
