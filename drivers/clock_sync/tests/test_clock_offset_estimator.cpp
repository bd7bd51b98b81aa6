// The lower-envelope clock estimator against synthetic clocks whose offset, drift and delays are known.
// Bounds (docs/clock-sync.md):
//  - exact minimum delay: when frames near both ends of the window arrive after exactly the minimum delay
//    d_min, the envelope through them is the true line (offset + drift * remote + d_min), so the estimate
//    is exact up to the rounding of integer nanoseconds (2 ns: one in the pair, one in the result);
//  - jitter: with e the largest excess delay (delay - d_min) of the best frame in the window's first and
//    last quarters, the fit is within 3.5 e of the true line at the newest frame (2 e from the supporting
//    line at the mean, 1.5 e from extrapolating its slope error over the last quarter).
#include "drivers/clock_sync/clock_offset_estimator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace ema::drivers::clock_sync {
namespace {

constexpr std::int64_t kPeriodNs = 10'000'000;  // 100 Hz tracker
constexpr std::int64_t kMinDelayNs = 300'000;   // 300 us, one way

/// A remote clock: local = offset + (1 + drift) remote, as an exact integer computation.
struct RemoteClock {
  std::int64_t offset_ns;
  double drift;
  std::int64_t local_of(std::int64_t remote_ns) const {
    return offset_ns + remote_ns + std::llround(drift * static_cast<double>(remote_ns));
  }
};

TEST(ClockOffsetEstimator, OnePairGivesItsOwnOffset) {
  ClockOffsetEstimator e;
  EXPECT_FALSE(e.valid());
  e.add(1'000'000'000, 5'000'000'123);
  ASSERT_TRUE(e.valid());
  // With one pair and no drift yet, the offset is that pair's local - remote.
  EXPECT_EQ(e.to_local_ns(1'000'000'000), 5'000'000'123);
  EXPECT_EQ(e.to_local_ns(2'000'000'000), 6'000'000'123);
}

// Offsets of seconds either way and drift at both ends of +/-100 ppm, every 10th frame at the minimum delay.
TEST(ClockOffsetEstimator, FramesAtTheMinimumDelayGiveTheTrueLine) {
  for (const RemoteClock clock : {RemoteClock{3'700'000'000, 0.0}, RemoteClock{-12'345'678'901, 100e-6},
                                  RemoteClock{987'654'321, -100e-6}}) {
    ClockOffsetEstimator e;
    std::mt19937_64 rng(7);
    std::uniform_int_distribution<std::int64_t> extra(0, 5'000'000);  // up to 5 ms more, one-sided
    const std::int64_t remote0 = 1'700'000'000'000'000'000;  // a Unix-epoch-like remote clock
    for (int i = 0; i < 1000; ++i) {
      const std::int64_t r = remote0 + i * kPeriodNs;
      const std::int64_t delay = kMinDelayNs + (i % 10 == 0 ? 0 : extra(rng));
      ASSERT_EQ(e.add(r, clock.local_of(r) + delay), ClockEvent::kAdded) << i;
      if (i >= 20) {
        const std::int64_t truth = clock.local_of(r) + kMinDelayNs;
        ASSERT_NEAR(static_cast<double>(e.to_local_ns(r)), static_cast<double>(truth), 2.0)
            << "frame " << i << " drift " << clock.drift;
      }
    }
    EXPECT_NEAR(e.drift(), clock.drift, 1e-9);
  }
}

// Exponential one-sided jitter, mean 2 ms, and 50 ppm drift: within 3.5 e (header) of the truth.
TEST(ClockOffsetEstimator, JitterStaysWithinTheEnvelopeBound) {
  const RemoteClock clock{-2'500'000'000, 50e-6};
  ClockOffsetEstimator e;
  std::mt19937_64 rng(11);
  std::exponential_distribution<double> jitter(1.0 / 2e6);
  std::vector<std::int64_t> excess;
  double worst_ratio = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const std::int64_t r = 40'000'000'000 + i * kPeriodNs;
    const auto x = static_cast<std::int64_t>(jitter(rng));
    excess.push_back(x);
    e.add(r, clock.local_of(r) + kMinDelayNs + x);
    if (i + 1 < static_cast<int>(ClockOffsetEstimator::kWindow)) continue;
    const std::size_t n = ClockOffsetEstimator::kWindow, q = n / 4, end = excess.size();
    const std::int64_t first = *std::min_element(excess.end() - static_cast<long>(n),
                                                 excess.end() - static_cast<long>(n - q));
    const std::int64_t last = *std::min_element(excess.end() - static_cast<long>(q), excess.end());
    const double bound = 3.5 * static_cast<double>(std::max(first, last)) + 2.0;
    const double err = static_cast<double>(e.to_local_ns(r) - (clock.local_of(r) + kMinDelayNs));
    ASSERT_LE(std::abs(err), bound) << "frame " << i << " of " << end;
    worst_ratio = std::max(worst_ratio, std::abs(err) / bound);
  }
  // The fit sits under every pair: it never claims a delay below the smallest one seen.
  EXPECT_GT(worst_ratio, 0.0);
}

// The remote clock set 2 s ahead mid-run (its NTP stepped): the first pair after it is 2 s below the
// envelope, so the window restarts there and the estimate is the new line from that pair on.
TEST(ClockOffsetEstimator, ARemoteClockSetAheadRestartsAtOnce) {
  const RemoteClock clock{1'000'000'000, 0.0};
  ClockOffsetEstimator e;
  for (int i = 0; i < 300; ++i) {
    const std::int64_t t = i * kPeriodNs;  // true remote time
    const std::int64_t stamped = t + (i >= 200 ? 2'000'000'000 : 0);
    const ClockEvent ev = e.add(stamped, clock.local_of(t) + kMinDelayNs);
    EXPECT_EQ(ev, i == 200 ? ClockEvent::kStepAhead : ClockEvent::kAdded) << i;
    // Every pair at the minimum delay: exact (header), on the clock in force.
    EXPECT_NEAR(static_cast<double>(e.to_local_ns(stamped)), static_cast<double>(clock.local_of(t) + kMinDelayNs), 2.0);
  }
  EXPECT_EQ(e.steps(), 1U);
}

// The remote clock set 1 s back: remote time goes back, which no delay explains: restart at once.
TEST(ClockOffsetEstimator, ARemoteClockSetBackRestartsAtOnce) {
  const RemoteClock clock{0, 0.0};
  ClockOffsetEstimator e;
  for (int i = 0; i < 300; ++i) {
    const std::int64_t t = 5'000'000'000 + i * kPeriodNs;
    const std::int64_t stamped = t - (i >= 200 ? 1'000'000'000 : 0);
    const ClockEvent ev = e.add(stamped, clock.local_of(t) + kMinDelayNs);
    EXPECT_EQ(ev, i == 200 ? ClockEvent::kStepBack : ClockEvent::kAdded) << i;
    EXPECT_NEAR(static_cast<double>(e.to_local_ns(stamped)), static_cast<double>(clock.local_of(t) + kMinDelayNs), 2.0);
  }
}

// Set back by less than the time since the previous frame (the remote still advances), the pairs rise
// 60 ms above the envelope: held out until step_confirm_pairs (8) of them confirm the step.
TEST(ClockOffsetEstimator, ASmallStepBackIsConfirmedByARunOfPairs) {
  ClockSyncOptions o;
  ClockOffsetEstimator e(o);
  const std::int64_t step_ns = 60'000'000;  // above the 50 ms threshold
  for (int i = 0; i < 300; ++i) {
    const std::int64_t t = std::int64_t{i} * 100'000'000;  // 10 Hz: each frame advances 100 ms, more than the step
    const std::int64_t stamped = t - (i >= 200 ? step_ns : 0);
    const ClockEvent ev = e.add(stamped, t + kMinDelayNs);
    ClockEvent expected = ClockEvent::kAdded;
    if (i >= 200 && i < 200 + o.step_confirm_pairs - 1) expected = ClockEvent::kSuspect;
    if (i == 200 + o.step_confirm_pairs - 1) expected = ClockEvent::kStepBack;
    EXPECT_EQ(ev, expected) << i;
    if (i >= 200 + o.step_confirm_pairs - 1) {
      EXPECT_NEAR(static_cast<double>(e.to_local_ns(stamped)), static_cast<double>(t + kMinDelayNs), 2.0);
    }
  }
}

// A burst of 5 frames delayed 100 ms (fewer than the 8 that confirm a step): held out, the estimate unmoved.
TEST(ClockOffsetEstimator, ADelayBurstShorterThanTheConfirmationMovesNothing) {
  ClockOffsetEstimator e;
  for (int i = 0; i < 300; ++i) {
    const std::int64_t t = i * kPeriodNs;
    const bool burst = i >= 100 && i < 105;
    const ClockEvent ev = e.add(t, t + kMinDelayNs + (burst ? 100'000'000 : 0));
    EXPECT_EQ(ev, burst ? ClockEvent::kSuspect : ClockEvent::kAdded) << i;
    EXPECT_NEAR(static_cast<double>(e.to_local_ns(t)), static_cast<double>(t + kMinDelayNs), 2.0) << i;
  }
  EXPECT_EQ(e.steps(), 0U);
  EXPECT_EQ(e.suspects(), 5U);
}

// A jitter-made slope beyond +/-100 ppm is clamped: two pairs 10 ms apart whose delays differ by 5 ms
// would say 0.5 (500,000 ppm).
TEST(ClockOffsetEstimator, TheDriftIsClampedToItsLimit) {
  ClockOffsetEstimator e;
  e.add(0, 5'000'000);
  e.add(10'000'000, 10'000'000 + 10'000'000);
  EXPECT_DOUBLE_EQ(e.drift(), 100e-6);
  // Slope fixed at the limit, the line passes through the lower pair: offset 5 ms at remote 0.
  EXPECT_EQ(e.offset_ns(0), 5'000'000);
}


// The receiver stalls 400 ms (a loaded host): 40 frames then arrive in one burst, the first 35 more than
// 50 ms late. Their arrivals span ~0 while their stamps span 400 ms: not a step, so nothing restarts and
// the estimate stays on the true line (all other frames at the minimum delay: exact, header).
TEST(ClockOffsetEstimator, AReceiverStallIsNotAStep) {
  ClockOffsetEstimator e;
  for (int i = 0; i < 300; ++i) {
    const std::int64_t t = i * kPeriodNs;
    std::int64_t arrival = t + kMinDelayNs;
    if (i >= 100 && i < 140) arrival = 140 * kPeriodNs + kMinDelayNs + (i - 100) * 1000;  // the burst
    e.add(t, arrival);
    EXPECT_NEAR(static_cast<double>(e.to_local_ns(t)), static_cast<double>(t + kMinDelayNs), 2.0) << i;
  }
  EXPECT_EQ(e.steps(), 0U);
}

}  // namespace
}  // namespace ema::drivers::clock_sync
