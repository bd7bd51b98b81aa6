// Percentile snapshots of a running or finished loop, for telemetry and the exit summary.
#pragma once

#include "firmware/rt/fixed_rate_runner.hpp"

#include <cstdint>
#include <string>

namespace ema::firmware::rt {

struct DurationPercentiles {
  std::int64_t p50_ns = 0;   ///< [ns] upper bound, 1 us resolution
  std::int64_t p99_ns = 0;   ///< [ns]
  std::int64_t p999_ns = 0;  ///< [ns] p99.9
  std::int64_t max_ns = 0;   ///< [ns] exact
  double mean_ns = 0.0;      ///< [ns]
};

struct TimingSnapshot {
  std::int64_t period_ns = 0;
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;
  std::uint64_t slips = 0;
  std::uint64_t skipped = 0;
  std::uint64_t overrun_faults = 0;
  DurationPercentiles wake_latency;
  DurationPercentiles compute;
};

/// Reads the statistics; callable from any thread while the loop runs (O(bins): not on the loop thread).
DurationPercentiles percentiles(const LatencyHistogram& h);
TimingSnapshot snapshot(const LoopStats& s);

/// Exit summary, three lines, e.g.
///   loop: 20000 cycles at 1000 Hz; overruns 0, slips 0, skipped 0, overrun faults 0; telemetry dropped 0
///   wake-up latency [us]: p50 3 p99 12 p99.9 40 max 83.2 mean 3.4
///   compute time [us]: p50 1 p99 2 p99.9 3 max 7.9 mean 0.8
std::string format_summary(const TimingSnapshot& s, std::uint64_t telemetry_dropped);

}  // namespace ema::firmware::rt
