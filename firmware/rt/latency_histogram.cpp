#include "firmware/rt/latency_histogram.hpp"

#include <cmath>

namespace ema::firmware::rt {

static_assert(std::atomic<std::uint64_t>::is_always_lock_free && std::atomic<std::int64_t>::is_always_lock_free,
              "the histogram is read by other threads through lock-free 64-bit atomics");

void LatencyHistogram::add(std::int64_t value_ns) noexcept {
  std::atomic<std::uint64_t>& b = bins_[bin_of(value_ns)];
  b.store(b.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  count_.store(count_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  sum_ns_.store(sum_ns_.load(std::memory_order_relaxed) + value_ns, std::memory_order_relaxed);
  if (value_ns > max_ns_.load(std::memory_order_relaxed)) max_ns_.store(value_ns, std::memory_order_relaxed);
}

double LatencyHistogram::mean_ns() const noexcept {
  const std::uint64_t n = count();
  return n == 0 ? 0.0 : static_cast<double>(sum_ns_.load(std::memory_order_relaxed)) / static_cast<double>(n);
}

std::int64_t LatencyHistogram::percentile_ns(double q) const noexcept {
  if (!(q > 0.0)) q = 0.0;
  if (q > 1.0) q = 1.0;
  // Total from the bins themselves: while the writer runs, count_ and the bins are not one snapshot, but
  // every bin only grows, so the rank found below always exists.
  std::uint64_t n = 0;
  for (const auto& b : bins_) n += b.load(std::memory_order_relaxed);
  if (n == 0) return 0;
  // Nearest rank ceil(q n); the small tolerance keeps 0.999 * 1000 at rank 999 despite rounding.
  auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(n) - 1e-9));
  if (rank < 1) rank = 1;
  const std::int64_t max = max_ns();
  std::uint64_t cum = 0;
  for (std::size_t i = 0; i < bins_.size(); ++i) {
    cum += bins_[i].load(std::memory_order_relaxed);
    if (cum >= rank) {
      if (i == kOverflowBin) return max;
      const std::int64_t edge = static_cast<std::int64_t>(i) * kBinNs;
      return edge < max ? edge : max;
    }
  }
  return max;
}

}  // namespace ema::firmware::rt
