// The bench's tracker clock (--tracker-clock): the reading it stamps a frame with, and the option's parsing.
#include "bench/options.hpp"
#include "bench/tracker_clock.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {

using ema::bench::parse_tracker_clock;
using ema::bench::TrackerClock;

constexpr std::int64_t kEpoch = 7'000'000'000;  // [ns] the bench's epoch on CLOCK_MONOTONIC

TEST(bench_TrackerClock, WithoutTheOptionTheStampIsClockMonotonic) {
  const TrackerClock c;
  EXPECT_FALSE(c.set());
  EXPECT_EQ(c.reading_ns(kEpoch, 0), kEpoch);
  EXPECT_EQ(c.reading_ns(kEpoch, 3'210'000'000), kEpoch + 3'210'000'000);
}

TEST(bench_TrackerClock, OffsetDriftAndStepAddUp) {
  TrackerClock c;
  c.offset_s = -0.5;
  c.drift_ppm = 100.0;
  c.step_at_s = 4.0;
  c.step_s = 0.020;
  ASSERT_TRUE(c.set());
  // At the start: the offset alone.
  EXPECT_EQ(c.reading_ns(kEpoch, 0), kEpoch - 500'000'000);
  // 2 s later: 100 ppm of 2 s is 200 us gained.
  EXPECT_EQ(c.reading_ns(kEpoch, 2'000'000'000), kEpoch + 2'000'000'000 - 500'000'000 + 200'000);
  // Just before the step and at it: 20 ms more from the step's instant on.
  const std::int64_t before = c.reading_ns(kEpoch, 3'999'999'999);
  const std::int64_t at = c.reading_ns(kEpoch, 4'000'000'000);
  EXPECT_EQ(at - before, 1 + 20'000'000);
  EXPECT_EQ(at, kEpoch + 4'000'000'000 - 500'000'000 + 400'000 + 20'000'000);
}

TEST(bench_TrackerClock, AStepBackMakesTheStampsGoBack) {
  TrackerClock c;
  c.step_at_s = 1.0;
  c.step_s = -0.020;
  const std::int64_t frame = 10'000'000;  // 100 Hz
  EXPECT_LT(c.reading_ns(kEpoch, 1'000'000'000), c.reading_ns(kEpoch, 1'000'000'000 - frame));
}

TEST(bench_TrackerClock, ParsesTwoOrFourFields) {
  std::string error;
  auto c = parse_tracker_clock("0.5:100", error);
  ASSERT_TRUE(c) << error;
  EXPECT_EQ(c->offset_s, 0.5);
  EXPECT_EQ(c->drift_ppm, 100.0);
  EXPECT_EQ(c->step_s, 0.0);
  c = parse_tracker_clock("-2.5:-37.5:4:-0.02", error);
  ASSERT_TRUE(c) << error;
  EXPECT_EQ(c->offset_s, -2.5);
  EXPECT_EQ(c->drift_ppm, -37.5);
  EXPECT_EQ(c->step_at_s, 4.0);
  EXPECT_EQ(c->step_s, -0.02);
}

// Each refusal names the field, the value given and what the field allows.
void expect_refused(const std::string& value, const std::string& part) {
  std::string error;
  EXPECT_FALSE(parse_tracker_clock(value, error)) << value;
  EXPECT_NE(error.find(part), std::string::npos) << value << ": " << error;
  EXPECT_NE(error.find("OFFSET_S:DRIFT_PPM[:STEP_AT_S:STEP_S]"), std::string::npos) << error;
}

TEST(bench_TrackerClock, RefusesBadFieldsByName) {
  expect_refused("0.5", "2 or 4 fields, 1 given");
  expect_refused("0.5:100:4", "2 or 4 fields, 3 given");
  expect_refused("abc:100", "OFFSET_S 'abc' is not seconds in [-1e+06, 1e+06]");
  expect_refused("2e6:0", "OFFSET_S '2e6'");
  expect_refused("0.5:150", "DRIFT_PPM '150' is not ppm in [-100, 100]");
  expect_refused("0.5:-100.5", "DRIFT_PPM '-100.5'");
  expect_refused("0.5:100:-1:0.02", "STEP_AT_S '-1'");
  expect_refused("0.5:100:4:0", "STEP_S '0' is not seconds in [-10, 10], non-zero");
  expect_refused("0.5:100:4:11", "STEP_S '11'");
  expect_refused("0.5:100:4:", "STEP_S ''");
}

}  // namespace
