#include "bench/frame_faults.hpp"

#include "drivers/can/protocol.hpp"

namespace ema::bench {

using namespace drivers::can;

bool e2e_protected(const Frame& f) {
  switch (classify(f.id).kind) {
    case MessageKind::kSetpointGroup:
    case MessageKind::kSetpointFd:
    case MessageKind::kHeartbeat:
    case MessageKind::kStatus:
    case MessageKind::kEmcy:
      return f.len >= 2;
    default:
      return false;
  }
}

void FrameFaultInjector::pass(const Frame& f, std::int64_t now_ns, std::vector<Frame>& out) {
  if (!c_.any() || !e2e_protected(f)) {
    out.push_back(f);
    return;
  }
  ++n_.frames;
  if (window_at(c_.bursts, now_ns)) {
    // Only the CRC byte changes (the last one, drivers/can/e2e.hpp): a CRC failure, never a bad value.
    Frame bad = f;
    bad.data[static_cast<std::size_t>(f.len - 1)] ^= 0xFFU;
    ++n_.burst_corrupted;
    out.push_back(bad);
    return;
  }
  // One draw per frame, split into the shares, so the shares are exact and independent of each other.
  const double r = u_(rng_);
  double edge = c_.drop_share;
  if (r < edge) {
    ++n_.dropped;
    return;
  }
  edge += c_.corrupt_share;
  if (r < edge) {
    ++n_.corrupted;
    Frame bad = f;
    std::uniform_int_distribution<int> bit(0, f.len * 8 - 1);
    const int b = bit(rng_);
    bad.data[static_cast<std::size_t>(b / 8)] ^= static_cast<std::uint8_t>(1U << (b % 8));
    out.push_back(bad);
    return;
  }
  edge += c_.repeat_share;
  if (r < edge) {
    ++n_.repeated;
    out.push_back(f);
    out.push_back(f);
    return;
  }
  edge += c_.delay_share;
  if (r < edge) {
    ++n_.delayed;
    held_.push_back({now_ns + c_.delay_ns, f});
    return;
  }
  out.push_back(f);
}

void FrameFaultInjector::due(std::int64_t now_ns, std::vector<Frame>& out) {
  while (!held_.empty() && held_.front().due_ns <= now_ns) {
    out.push_back(held_.front().frame);
    held_.pop_front();
  }
}

}  // namespace ema::bench
