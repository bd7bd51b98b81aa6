// The minimal pacer: absolute-time wake-ups, overruns and slips counted, no catch-up bursts.
#include "firmware/can/pacer.hpp"

#include <gtest/gtest.h>

#include <ctime>

namespace {

using ema::firmware::can::monotonic_ns;
using ema::firmware::can::Pacer;

void busy_for(std::int64_t ns) {
  const std::int64_t end = monotonic_ns() + ns;
  while (monotonic_ns() < end) {
  }
}

TEST(firmware_can_Pacer, WakesAtAbsoluteBoundaries) {
  // 50 ms periods: coarse enough that a loaded build machine does not turn them into overruns.
  constexpr std::int64_t kPeriod = 50'000'000;
  const std::int64_t start = monotonic_ns();
  Pacer p(start, kPeriod);
  for (int k = 1; k <= 3; ++k) {
    busy_for(kPeriod / 5);  // work shorter than the period does not shift the boundaries
    p.wait_next();
    EXPECT_GE(monotonic_ns(), start + k * kPeriod);
  }
  EXPECT_LT(monotonic_ns(), start + 4 * kPeriod);
}

TEST(firmware_can_Pacer, LateCycleIsAnOverrunAndMissedBoundariesAreSlips) {
  constexpr std::int64_t kPeriod = 20'000'000;
  Pacer p(monotonic_ns(), kPeriod);
  busy_for(3 * kPeriod + kPeriod / 2);  // 3.5 periods of work: boundaries 1, 2 and 3 are past
  p.wait_next();
  EXPECT_EQ(p.overruns(), 1U);
  EXPECT_EQ(p.slips(), 2U);  // boundary 1 was this cycle's; 2 and 3 are skipped, no catch-up burst
}

}  // namespace
