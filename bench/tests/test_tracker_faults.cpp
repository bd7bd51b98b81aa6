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
  inj.apply(1'000'000'000'000, d);
  EXPECT_EQ(d.position_m, two_axes().position_m);
  EXPECT_EQ(inj.counters().offset + inj.counters().nan, 0U);
}

TEST(bench_TrackerFaults, OffsetShiftsAxisZeroFromItsStartOn) {
  TrackerFaultConfig c;
  c.offset_from_ns = 2'000;
  c.offset_m = 0.2;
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
  c.offset_from_ns = 0;
  c.offset_m = 0.2;
  c.nan_from_ns = 5'000;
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

}  // namespace
