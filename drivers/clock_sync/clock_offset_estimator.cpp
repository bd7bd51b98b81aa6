#include "drivers/clock_sync/clock_offset_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ema::drivers::clock_sync {

const char* to_string(ClockEvent e) {
  switch (e) {
    case ClockEvent::kAdded: return "added";
    case ClockEvent::kStepAhead: return "remote clock stepped ahead";
    case ClockEvent::kStepBack: return "remote clock stepped back";
    case ClockEvent::kSuspect: return "above the envelope, held out";
  }
  return "?";
}

void ClockOffsetEstimator::restart() {
  head_ = 0;
  count_ = 0;
  pending_count_ = 0;
  ++steps_;
}

void ClockOffsetEstimator::push(const Pair& p) {
  if (count_ < kWindow) {
    ring_[(head_ + count_) % kWindow] = p;
    ++count_;
  } else {
    ring_[head_] = p;  // the oldest slot becomes the newest
    head_ = (head_ + 1) % kWindow;
  }
}

double ClockOffsetEstimator::envelope_at(std::int64_t remote_ns) const {
  return intercept_ns_ + slope_ * static_cast<double>(remote_ns - ref_remote_ns_);
}

std::int64_t ClockOffsetEstimator::to_local_ns(std::int64_t remote_ns) const {
  return remote_ns + ref_offset_ns_ + std::llround(envelope_at(remote_ns));
}

void ClockOffsetEstimator::fit() {
  ref_remote_ns_ = at(0).remote_ns;
  ref_offset_ns_ = at(0).offset_ns;
  const auto x = [&](std::size_t i) { return static_cast<double>(at(i).remote_ns - ref_remote_ns_); };
  const auto y = [&](std::size_t i) { return static_cast<double>(at(i).offset_ns - ref_offset_ns_); };
  // Lower convex hull by Andrew's monotone chain: the pairs are already in increasing remote time.
  std::size_t h = 0;
  double mean_x = 0.0;
  for (std::size_t i = 0; i < count_; ++i) {
    mean_x += x(i);
    while (h >= 2) {
      const std::size_t a = hull_[h - 2], b = hull_[h - 1];
      const double cross = (x(b) - x(a)) * (y(i) - y(a)) - (y(b) - y(a)) * (x(i) - x(a));
      if (cross > 0.0) break;  // a left turn: b stays on the lower hull
      --h;
    }
    hull_[h++] = i;
  }
  mean_x /= static_cast<double>(count_);
  slope_ = 0.0;
  intercept_ns_ = y(hull_[0]);
  // The supporting line at the mean remote time: the hull edge whose span contains it.
  for (std::size_t k = 0; k + 1 < h; ++k) {
    const std::size_t a = hull_[k], b = hull_[k + 1];
    if (x(b) >= mean_x) {
      slope_ = (y(b) - y(a)) / (x(b) - x(a));
      intercept_ns_ = y(a) - slope_ * x(a);
      break;
    }
  }
  // A slope beyond the drift limit is jitter: with the slope fixed at the limit, the highest line under
  // every pair passes through the pair that minimises y - slope x.
  if (std::abs(slope_) > options_.max_drift) {
    slope_ = std::copysign(options_.max_drift, slope_);
    double lowest = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < count_; ++i) lowest = std::fmin(lowest, y(i) - slope_ * x(i));
    intercept_ns_ = lowest;
  }
}

ClockEvent ClockOffsetEstimator::add(std::int64_t remote_ns, std::int64_t local_ns) {
  const Pair p{remote_ns, local_ns - remote_ns};
  if (count_ == 0) {
    push(p);
    fit();
    return ClockEvent::kAdded;
  }
  const Pair& last = at(count_ - 1);
  if (remote_ns < last.remote_ns) {
    // The remote clock went back: nothing in the window describes it any more.
    restart();
    push(p);
    fit();
    return ClockEvent::kStepBack;
  }
  if (remote_ns == last.remote_ns) {
    // The same remote instant twice: the earlier arrival bounds the offset better.
    if (p.offset_ns < last.offset_ns) ring_[(head_ + count_ - 1) % kWindow] = p;
    fit();
    return ClockEvent::kAdded;
  }
  const double residual = static_cast<double>(p.offset_ns - ref_offset_ns_) - envelope_at(remote_ns);
  const auto threshold = static_cast<double>(options_.step_threshold_ns);
  if (residual < -threshold) {
    // Far below the envelope: a negative delay under the old fit, so the remote clock jumped ahead.
    restart();
    push(p);
    fit();
    return ClockEvent::kStepAhead;
  }
  if (residual > threshold) {
    // Far above: a delay spike, or the remote clock set back; only a run of such pairs is a step.
    ++suspects_;
    if (pending_count_ < static_cast<int>(kWindow)) pending_[static_cast<std::size_t>(pending_count_++)] = p;
    if (pending_count_ < options_.step_confirm_pairs) return ClockEvent::kSuspect;
    // A stalled receiver also produces a run of late pairs, but they arrive in a burst: their arrivals
    // span much less time than their stamps. A remote clock set back keeps the arrivals' spacing.
    const Pair& first = pending_[0];
    const std::int64_t remote_span = p.remote_ns - first.remote_ns;
    const std::int64_t local_span = (p.remote_ns + p.offset_ns) - (first.remote_ns + first.offset_ns);
    if (2 * local_span < remote_span) return ClockEvent::kSuspect;
    const int n = std::min(pending_count_, static_cast<int>(kWindow));
    restart();
    for (int i = 0; i < n; ++i) push(pending_[static_cast<std::size_t>(i)]);
    fit();
    return ClockEvent::kStepBack;
  }
  pending_count_ = 0;
  push(p);
  fit();
  return ClockEvent::kAdded;
}

}  // namespace ema::drivers::clock_sync
