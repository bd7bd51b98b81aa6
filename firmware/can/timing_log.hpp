// The loop's timing as telemetry on the CAN HAL: RUN.timing.csv beside RUN.csv (README.md, Running).
#pragma once

#include "firmware/rt/fixed_rate_runner.hpp"
#include "control/types.hpp"
#include "firmware/rt/loop_summary.hpp"
#include "firmware/rt/monotonic_clock.hpp"

#include <cstdint>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

namespace ema::firmware::can {

/// The loop's timing as telemetry: one CSV row per second (and one at the end) with the counters and the
/// percentiles of wake-up latency and compute time since start. Written on the logger thread, from the
/// runner's statistics (atomics and histograms that any thread may read).
class TimingLog {
 public:
  TimingLog(const std::string& path, std::int64_t epoch_ns) : path_(path), epoch_ns_(epoch_ns) {
    f_ = std::fopen(path.c_str(), "w");
    if (!f_) throw std::runtime_error("cannot open timing log " + path + ": " + std::strerror(errno));
    std::fputs("t_s,cycles,overruns,slips,skipped,overrun_faults,telemetry_dropped,"
               "wake_p50_us,wake_p99_us,wake_p999_us,wake_max_us,compute_p50_us,compute_p99_us,compute_p999_us,"
               "compute_max_us\n",
               f_);
  }
  ~TimingLog() {
    if (f_) std::fclose(f_);
  }
  TimingLog(const TimingLog&) = delete;
  TimingLog& operator=(const TimingLog&) = delete;

  /// A row if a second has passed since the last one.
  void maybe_write(const rt::LoopStats& stats, std::uint64_t telemetry_dropped) {
    if (rt::monotonic_now_ns() - last_ns_ >= 1'000'000'000) write(rt::snapshot(stats), telemetry_dropped);
  }
  /// A row now.
  void write(const rt::TimingSnapshot& t, std::uint64_t telemetry_dropped) {
    const std::int64_t now = rt::monotonic_now_ns();
    last_ns_ = now;
    const auto us = [](std::int64_t ns) { return static_cast<double>(ns) * 1e-3; };
    std::fprintf(f_, "%.3f,%llu,%llu,%llu,%llu,%llu,%llu,%.1f,%.1f,%.1f,%.1f,%.1f,%.1f,%.1f,%.1f\n",
                 control::to_seconds(now - epoch_ns_), static_cast<unsigned long long>(t.cycles),
                 static_cast<unsigned long long>(t.overruns), static_cast<unsigned long long>(t.slips),
                 static_cast<unsigned long long>(t.skipped), static_cast<unsigned long long>(t.overrun_faults),
                 static_cast<unsigned long long>(telemetry_dropped), us(t.wake_latency.p50_ns),
                 us(t.wake_latency.p99_ns), us(t.wake_latency.p999_ns), us(t.wake_latency.max_ns),
                 us(t.compute.p50_ns), us(t.compute.p99_ns), us(t.compute.p999_ns), us(t.compute.max_ns));
    std::fflush(f_);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::int64_t epoch_ns_;
  std::int64_t last_ns_ = 0;
  std::FILE* f_ = nullptr;
};

/// run.csv -> run.timing.csv
std::string timing_path(const std::string& log_path);

}  // namespace ema::firmware::can
