#include "bench/bus_arbiter.hpp"

#include "drivers/can/bus_load_monitor.hpp"

#include <algorithm>
#include <limits>

namespace ema::bench {

void BusArbiter::pass(const drivers::can::Frame& f, std::int64_t now_ns) {
  ++n_.passed;
  std::deque<Waiting>& q = queues_[f.id];
  if (q.size() >= kQueueDepth) {
    ++n_.dropped;
    return;
  }
  q.push_back({now_ns, f});
}

void BusArbiter::babble(const drivers::can::Frame& f, std::int64_t from_ns, std::int64_t to_ns) {
  babble_ = f;
  babble_from_ns_ = from_ns;
  babble_to_ns_ = to_ns;
}

void BusArbiter::due(std::int64_t now_ns, std::vector<drivers::can::Frame>& out) {
  constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();
  for (;;) {
    // The bus is next contended when it is free and a frame waits: the earliest of the queues' heads, or
    // the babbler while it babbles.
    std::int64_t earliest = kNever;
    for (const auto& [id, q] : queues_)
      if (!q.empty()) earliest = std::min(earliest, q.front().arrival_ns);
    const std::int64_t babbler_ready = std::max(bus_free_ns_, babble_from_ns_);
    const bool babbler_contends = babbler_ready < babble_to_ns_;
    if (babbler_contends) earliest = std::min(earliest, babbler_ready);
    if (earliest == kNever) return;
    const std::int64_t start = std::max(bus_free_ns_, earliest);
    if (start > now_ns) return;
    // Of the senders waiting at the start, the lowest identifier wins.
    auto winner = queues_.end();
    for (auto it = queues_.begin(); it != queues_.end(); ++it)
      if (!it->second.empty() && it->second.front().arrival_ns <= start) {
        winner = it;
        break;
      }
    const bool babbler_wins = babbler_contends && babbler_ready <= start &&
                              (winner == queues_.end() || babble_.id < winner->first);
    Waiting w{start, babble_};
    if (!babbler_wins) w = winner->second.front();
    const std::int64_t end = start + drivers::can::frame_bus_time_ns(w.frame, false, nominal_bps_, data_bps_);
    if (end > now_ns) return;  // on the bus still; nothing can preempt it
    if (babbler_wins) {
      for (int k = 0; k < 4; ++k)
        w.frame.data[4 + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(n_.babbled >> (8 * k));
      ++n_.babbled;
    } else {
      winner->second.pop_front();
      ++n_.delivered;
      n_.longest_wait_ns = std::max(n_.longest_wait_ns, start - w.arrival_ns);
    }
    bus_free_ns_ = end;
    out.push_back(w.frame);
  }
}

std::size_t BusArbiter::waiting(std::uint32_t id) const {
  const auto it = queues_.find(id);
  return it == queues_.end() ? 0 : it->second.size();
}

std::size_t BusArbiter::waiting() const {
  std::size_t n = 0;
  for (const auto& [id, q] : queues_) n += q.size();
  return n;
}

}  // namespace ema::bench
