// Fixed-bin histogram of durations (wake-up latency, compute time) with nearest-rank percentiles.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

namespace ema::firmware::rt {

/// 1 us bins up to 10 ms plus an overflow bin; the real-time thread adds, any thread reads.
///
/// Bin i (1 <= i <= kBins) holds durations in ((i-1) us, i us]; bin 0 holds durations <= 0; bin kBins+1
/// holds everything above 10 ms. A percentile is reported as the upper edge of the bin that holds the
/// nearest-rank sample, clamped to the exact maximum: an upper bound, exact for whole microseconds.
/// Storage is inline (about 80 KB): create the histogram before the loop starts.
class LatencyHistogram {
 public:
  static constexpr std::int64_t kBinNs = 1'000;   ///< [ns] bin width
  static constexpr std::size_t kBins = 10'000;    ///< regular bins: 1 us .. 10 ms
  static constexpr std::size_t kOverflowBin = kBins + 1;

  /// Adds one duration. Called from the single writer thread (the real-time thread); never blocks or
  /// allocates: plain relaxed stores, no locked read-modify-write.
  void add(std::int64_t value_ns) noexcept;

  /// Samples added so far. Any thread.
  std::uint64_t count() const noexcept { return count_.load(std::memory_order_relaxed); }
  /// [ns] Largest sample (0 before the first). Any thread.
  std::int64_t max_ns() const noexcept { return max_ns_.load(std::memory_order_relaxed); }
  /// [ns] Mean of the samples (0 before the first). Any thread.
  double mean_ns() const noexcept;
  /// Count of bin i, 0 <= i <= kOverflowBin. Any thread.
  std::uint64_t bin(std::size_t i) const noexcept { return bins_[i].load(std::memory_order_relaxed); }

  /// [ns] Nearest-rank percentile, q in (0, 1]: the smallest bin upper edge below or at which at least
  /// ceil(q * count) samples lie, clamped to max_ns(); max_ns() when that sample overflowed; 0 when empty.
  /// Any thread; O(kBins), so call it off the real-time path.
  std::int64_t percentile_ns(double q) const noexcept;

  /// Bin index of a duration (exposed for tests and for writers of the bins).
  static constexpr std::size_t bin_of(std::int64_t value_ns) noexcept {
    if (value_ns <= 0) return 0;
    const std::int64_t i = (value_ns + kBinNs - 1) / kBinNs;  // ceil: ((i-1) us, i us]
    return i > static_cast<std::int64_t>(kBins) ? kOverflowBin : static_cast<std::size_t>(i);
  }

 private:
  std::array<std::atomic<std::uint64_t>, kBins + 2> bins_{};
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::int64_t> max_ns_{0};
  std::atomic<std::int64_t> sum_ns_{0};
};

}  // namespace ema::firmware::rt
