// The tracker's injected faults: when they start, what they change, and what they leave alone.
#include "bench/tracker_faults.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using ema::drivers::udp::PositionDatagram;
using ema::bench::TrackerFaultConfig;
using ema::bench::TrackerFaultInjector;

PositionDatagram two_axes() {
  PositionDatagram d;
  d.axes = 2;
  d.sequence = 7;
  d.timestamp_ns = 123;
  d.position_m = {1e-3, -2e-3, 0.0};
  return d;
}

TEST(bench_TrackerFaults, NoneConfiguredChangesNothing) {
  TrackerFaultInjector inj(TrackerFaultConfig{});
  PositionDatagram d = two_axes();
  EXPECT_TRUE(inj.apply(1'000'000'000'000, d));
  EXPECT_EQ(d.position_m, two_axes().position_m);
  EXPECT_EQ(inj.counters().offset + inj.counters().nan, 0U);
}

TEST(bench_TrackerFaults, OffsetShiftsAxisZeroFromItsStartOn) {
  TrackerFaultConfig c;
  c.offset = {{2'000, ema::bench::kNeverNs, 0.2}};
  TrackerFaultInjector inj(c);
  PositionDatagram before = two_axes(), at = two_axes();
  inj.apply(1'999, before);
  inj.apply(2'000, at);
  EXPECT_EQ(before.position_m[0], 1e-3);
  EXPECT_DOUBLE_EQ(at.position_m[0], 1e-3 + 0.2);
  EXPECT_EQ(at.position_m[1], -2e-3);  // the other axes, the sequence and the time are untouched
  EXPECT_EQ(at.sequence, 7U);
  EXPECT_EQ(at.timestamp_ns, 123);
  EXPECT_EQ(inj.counters().offset, 1U);
}

TEST(bench_TrackerFaults, NanReplacesEveryCarriedAxisAndWinsOverTheOffset) {
  TrackerFaultConfig c;
  c.offset = {{0, ema::bench::kNeverNs, 0.2}};
  c.nan = {{5'000, ema::bench::kNeverNs}};
  TrackerFaultInjector inj(c);
  PositionDatagram d = two_axes();
  inj.apply(5'000, d);
  EXPECT_TRUE(std::isnan(d.position_m[0]));
  EXPECT_TRUE(std::isnan(d.position_m[1]));
  EXPECT_EQ(d.position_m[2], 0.0);  // not carried: the encoder sends it as zero anyway
  EXPECT_EQ(d.sequence, 7U);        // still in order: the receiver hands it to the loop
  EXPECT_EQ(inj.counters().nan, 1U);
  EXPECT_EQ(inj.counters().offset, 0U);
}

TEST(bench_TrackerFaults, EachFaultActsInItsSpansOnlyAndAStopSendsNothing) {
  TrackerFaultConfig c;
  c.stop = {{1'000, 2'000}};
  c.nan = {{3'000, 4'000}, {5'000, 6'000}};
  c.offset = {{0, 10'000, 0.2}};
  TrackerFaultInjector inj(c);
  PositionDatagram stopped = two_axes(), between = two_axes(), nan = two_axes(), after = two_axes();
  EXPECT_FALSE(inj.apply(1'500, stopped));  // the stop wins over the offset
  EXPECT_TRUE(inj.apply(4'000, between));   // the first NaN span is half-open: over, the offset again
  EXPECT_DOUBLE_EQ(between.position_m[0], 1e-3 + 0.2);
  EXPECT_TRUE(inj.apply(5'999, nan));       // the second span's last instant
  EXPECT_TRUE(std::isnan(nan.position_m[0]));
  EXPECT_TRUE(inj.apply(10'000, after));    // every span over: nothing altered
  EXPECT_EQ(after.position_m, two_axes().position_m);
  EXPECT_EQ(inj.counters().stopped, 1U);
  EXPECT_EQ(inj.counters().nan, 1U);
  EXPECT_EQ(inj.counters().offset, 1U);
}

}  // namespace
