// A lock-free single-producer single-consumer ring: how records leave the real-time thread.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

namespace ema::firmware::rt {

/// Cache-line size assumed for padding (x86-64, Cortex-A53/A72 and i.MX8 cores all use 64 bytes).
inline constexpr std::size_t kCacheLineBytes = 64;

/// Fixed-capacity ring of T between exactly one producer thread and exactly one consumer thread.
///
/// The producer never waits: try_push() on a full ring drops the record and counts it. Indices are
/// free-running 64-bit counters (they never wrap in practice), published with release and read with
/// acquire, so a consumer that sees an index also sees the slot written before it. Each index sits on its
/// own cache line so that the two threads do not false-share. The storage is inline: allocate the ring
/// once at start-up (static or heap), never on the real-time thread.
template <typename T, std::size_t Capacity>
class SpscRing {
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0, "capacity must be a power of two");
  static_assert(std::atomic<std::uint64_t>::is_always_lock_free, "the ring needs lock-free 64-bit atomics");

 public:
  static constexpr std::size_t kCapacity = Capacity;

  /// Producer side. Copies r into the ring; returns false (and counts a drop) when the ring is full.
  /// Called from the producer thread only (the real-time thread); never blocks, never allocates.
  bool try_push(const T& r) noexcept {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_cache_ >= Capacity) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head - tail_cache_ >= Capacity) {
        // Only the producer writes dropped_; a plain load and store is enough and avoids a locked RMW.
        dropped_.store(dropped_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
        return false;
      }
    }
    slots_[head & kMask] = r;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Consumer side. Moves the oldest record into out; returns false when the ring is empty.
  /// Called from the consumer thread only.
  bool try_pop(T& out) noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail == head_cache_) return false;
    }
    out = slots_[tail & kMask];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Records pushed and not yet popped (approximate while both sides run). Any thread.
  std::size_t size() const noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_acquire);
    const std::uint64_t head = head_.load(std::memory_order_acquire);
    return static_cast<std::size_t>(head - tail);
  }
  /// Records accepted by try_push since construction. Any thread.
  std::uint64_t pushed() const noexcept { return head_.load(std::memory_order_acquire); }
  /// Records refused because the ring was full. Any thread.
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  static constexpr std::uint64_t kMask = Capacity - 1;

  // Producer's line: its index, its cached view of the consumer's index, its drop counter.
  alignas(kCacheLineBytes) std::atomic<std::uint64_t> head_{0};
  std::uint64_t tail_cache_ = 0;
  std::atomic<std::uint64_t> dropped_{0};
  // Consumer's line.
  alignas(kCacheLineBytes) std::atomic<std::uint64_t> tail_{0};
  std::uint64_t head_cache_ = 0;
  alignas(kCacheLineBytes) std::array<T, Capacity> slots_{};
};

}  // namespace ema::firmware::rt
