#include "firmware/rt/latency_histogram.hpp"

#include <gtest/gtest.h>

#include <memory>

namespace ema::firmware::rt {
namespace {

TEST(rt_LatencyHistogram, PercentilesOfAUniformSetOfWholeMicroseconds) {
  // Samples 1, 2, ..., 1000 us (N = 1000), each on its bin's upper edge. Nearest rank ceil(qN):
  // p50 -> rank 500 -> 500 us; p99 -> rank 990 -> 990 us; p99.9 -> rank 999 -> 999 us; max 1000 us.
  auto h = std::make_unique<LatencyHistogram>();
  for (int k = 1; k <= 1000; ++k) h->add(k * 1000LL);
  EXPECT_EQ(h->count(), 1000u);
  EXPECT_EQ(h->percentile_ns(0.5), 500'000);
  EXPECT_EQ(h->percentile_ns(0.99), 990'000);
  EXPECT_EQ(h->percentile_ns(0.999), 999'000);
  EXPECT_EQ(h->percentile_ns(1.0), 1'000'000);
  EXPECT_EQ(h->max_ns(), 1'000'000);
  // Mean of 1..1000 us = 500.5 us.
  EXPECT_DOUBLE_EQ(h->mean_ns(), 500'500.0);
}

TEST(rt_LatencyHistogram, APercentileIsTheUpperEdgeOfItsMicrosecondBin) {
  // Samples k us - 300 ns, k = 1..100, fall in bin k = ((k-1) us, k us]. p50 -> rank 50 -> 50 us, an upper
  // bound 300 ns above the true 49.7 us; p99 -> rank 99 -> 99 us.
  auto h = std::make_unique<LatencyHistogram>();
  for (int k = 1; k <= 100; ++k) h->add(k * 1000LL - 300);
  EXPECT_EQ(h->percentile_ns(0.5), 50'000);
  EXPECT_EQ(h->percentile_ns(0.99), 99'000);
  // The maximum is exact and no percentile exceeds it: p100 lies in bin 100 whose edge (100 us) is
  // clamped to the exact 99.7 us.
  EXPECT_EQ(h->max_ns(), 99'700);
  EXPECT_EQ(h->percentile_ns(1.0), 99'700);
}

TEST(rt_LatencyHistogram, SamplesBeyondTenMillisecondsReportTheExactMaximum) {
  // 990 samples of 5 us and 10 of 15 ms (overflow). p99 -> rank 990 -> the last 5 us sample; p99.9 -> rank
  // 999 lies in the overflow bin, whose only honest value is the exact maximum, 15 ms.
  auto h = std::make_unique<LatencyHistogram>();
  for (int i = 0; i < 990; ++i) h->add(5'000);
  for (int i = 0; i < 10; ++i) h->add(15'000'000);
  EXPECT_EQ(h->bin(LatencyHistogram::kOverflowBin), 10u);
  EXPECT_EQ(h->percentile_ns(0.99), 5'000);
  EXPECT_EQ(h->percentile_ns(0.999), 15'000'000);
  EXPECT_EQ(h->max_ns(), 15'000'000);
}

TEST(rt_LatencyHistogram, NonPositiveDurationsFallInBinZero) {
  auto h = std::make_unique<LatencyHistogram>();
  h->add(-5);
  h->add(0);
  EXPECT_EQ(h->bin(0), 2u);
  EXPECT_EQ(h->percentile_ns(0.99), 0);
}

TEST(rt_LatencyHistogram, AnEmptyHistogramReportsZero) {
  auto h = std::make_unique<LatencyHistogram>();
  EXPECT_EQ(h->percentile_ns(0.5), 0);
  EXPECT_EQ(h->max_ns(), 0);
  EXPECT_EQ(h->mean_ns(), 0.0);
}

TEST(rt_LatencyHistogram, BinBoundaries) {
  EXPECT_EQ(LatencyHistogram::bin_of(1), 1u);
  EXPECT_EQ(LatencyHistogram::bin_of(1000), 1u);
  EXPECT_EQ(LatencyHistogram::bin_of(1001), 2u);
  EXPECT_EQ(LatencyHistogram::bin_of(10'000'000), LatencyHistogram::kBins);
  EXPECT_EQ(LatencyHistogram::bin_of(10'000'001), LatencyHistogram::kOverflowBin);
}

}  // namespace
}  // namespace ema::firmware::rt
