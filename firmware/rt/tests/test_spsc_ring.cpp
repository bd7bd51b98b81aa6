#include "firmware/rt/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <thread>

namespace ema::firmware::rt {
namespace {

TEST(rt_SpscRing, PopsRecordsInTheOrderTheyWerePushed) {
  SpscRing<int, 8> ring;
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(ring.try_push(i));
  int v = -1;
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(ring.try_pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(ring.try_pop(v));
}

TEST(rt_SpscRing, KeepsOrderAcrossTheWrapOfTheIndices) {
  // 3 pushes and 3 pops per round over 10 rounds on 4 slots: the slot index wraps 7 times.
  SpscRing<int, 4> ring;
  int next_in = 0;
  int next_out = 0;
  for (int round = 0; round < 10; ++round) {
    for (int k = 0; k < 3; ++k) ASSERT_TRUE(ring.try_push(next_in++));
    int v = -1;
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(ring.try_pop(v));
      EXPECT_EQ(v, next_out++);
    }
  }
  EXPECT_EQ(ring.dropped(), 0u);
}

TEST(rt_SpscRing, AFullRingDropsNewRecordsAndCountsThem) {
  // Capacity 4: pushes 0..3 fit, 4..9 (six records) are dropped; the oldest four survive.
  SpscRing<int, 4> ring;
  int accepted = 0;
  for (int i = 0; i < 10; ++i) accepted += ring.try_push(i) ? 1 : 0;
  EXPECT_EQ(accepted, 4);
  EXPECT_EQ(ring.dropped(), 6u);
  EXPECT_EQ(ring.size(), 4u);
  int v = -1;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.try_pop(v));
    EXPECT_EQ(v, i);
  }
  // Room again after the consumer caught up; the drop count stays.
  EXPECT_TRUE(ring.try_push(42));
  EXPECT_EQ(ring.dropped(), 6u);
}

TEST(rt_SpscRing, ConcurrentProducerAndConsumerLoseNothingThatWasAccepted) {
  // The producer pushes 0..N-1 without waiting (some pushes are dropped when the ring is full); the
  // consumer must see the accepted values strictly increasing, and accepted + dropped == N.
  constexpr std::uint64_t kN = 2'000'000;
  auto ring = std::make_unique<SpscRing<std::uint64_t, 256>>();
  std::atomic<bool> done{false};
  std::uint64_t received = 0;
  bool ordered = true;
  std::thread consumer([&] {
    std::uint64_t v = 0;
    std::uint64_t last = 0;
    for (;;) {
      // Read the flag before draining: once it is seen set, every push is visible and one drain ends it.
      const bool finished = done.load(std::memory_order_acquire);
      while (ring->try_pop(v)) {
        if (received > 0 && v <= last) ordered = false;
        last = v;
        ++received;
      }
      if (finished) break;
    }
  });
  std::uint64_t accepted = 0;
  for (std::uint64_t i = 0; i < kN; ++i) accepted += ring->try_push(i) ? 1 : 0;
  done.store(true, std::memory_order_release);
  consumer.join();
  EXPECT_TRUE(ordered);
  EXPECT_EQ(received, accepted);
  EXPECT_EQ(accepted + ring->dropped(), kN);
  EXPECT_GT(received, 0u);
}

TEST(rt_SpscRing, CarriesWholeRecordsBetweenThreads) {
  // A torn record (half from one push, half from another) would break the a + b == 0 invariant.
  struct Pair {
    std::int64_t a = 0;
    std::int64_t b = 0;
    std::int64_t pad[6] = {};
  };
  constexpr int kN = 200'000;
  auto ring = std::make_unique<SpscRing<Pair, 64>>();
  std::atomic<bool> done{false};
  bool whole = true;
  std::thread consumer([&] {
    Pair p;
    for (;;) {
      const bool finished = done.load(std::memory_order_acquire);
      while (ring->try_pop(p)) whole = whole && p.a + p.b == 0;
      if (finished) break;
    }
  });
  for (int i = 1; i <= kN; ++i) (void)ring->try_push(Pair{i, -i, {}});
  done.store(true, std::memory_order_release);
  consumer.join();
  EXPECT_TRUE(whole);
}

}  // namespace
}  // namespace ema::firmware::rt
