#include "firmware/rt/loop_summary.hpp"

#include <cinttypes>
#include <cstdio>

namespace ema::firmware::rt {
namespace {

double us(std::int64_t ns) { return static_cast<double>(ns) / 1e3; }

void append_line(std::string& out, const char* label, const DurationPercentiles& p) {
  char line[200];
  std::snprintf(line, sizeof line, "%s [us]: p50 %.0f p99 %.0f p99.9 %.0f max %.1f mean %.1f\n", label, us(p.p50_ns),
                us(p.p99_ns), us(p.p999_ns), us(p.max_ns), p.mean_ns / 1e3);
  out += line;
}

}  // namespace

DurationPercentiles percentiles(const LatencyHistogram& h) {
  DurationPercentiles p;
  p.p50_ns = h.percentile_ns(0.5);
  p.p99_ns = h.percentile_ns(0.99);
  p.p999_ns = h.percentile_ns(0.999);
  p.max_ns = h.max_ns();
  p.mean_ns = h.mean_ns();
  return p;
}

TimingSnapshot snapshot(const LoopStats& s) {
  TimingSnapshot t;
  t.period_ns = s.period_ns.load(std::memory_order_relaxed);
  t.cycles = s.cycles.load(std::memory_order_relaxed);
  t.overruns = s.overruns.load(std::memory_order_relaxed);
  t.slips = s.slips.load(std::memory_order_relaxed);
  t.skipped = s.skipped.load(std::memory_order_relaxed);
  t.overrun_faults = s.overrun_faults.load(std::memory_order_relaxed);
  t.wake_latency = percentiles(s.wake_latency);
  t.compute = percentiles(s.compute);
  return t;
}

std::string format_summary(const TimingSnapshot& s, std::uint64_t telemetry_dropped) {
  char line[240];
  const double rate_hz = s.period_ns > 0 ? 1e9 / static_cast<double>(s.period_ns) : 0.0;
  std::snprintf(line, sizeof line,
                "loop: %" PRIu64 " cycles at %.0f Hz; overruns %" PRIu64 ", slips %" PRIu64 ", skipped %" PRIu64
                ", overrun faults %" PRIu64 "; telemetry dropped %" PRIu64 "\n",
                s.cycles, rate_hz, s.overruns, s.slips, s.skipped, s.overrun_faults, telemetry_dropped);
  std::string out = line;
  append_line(out, "wake-up latency", s.wake_latency);
  append_line(out, "compute time", s.compute);
  return out;
}

}  // namespace ema::firmware::rt
