#include "firmware/rt/fixed_rate_runner.hpp"

#include <time.h>

#include <cerrno>
#include <stdexcept>

namespace ema::firmware::rt {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;

timespec to_timespec(std::int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / kNsPerS);
  ts.tv_nsec = static_cast<long>(t_ns % kNsPerS);
  return ts;
}

// Single-writer counter update: a relaxed load and store, no locked read-modify-write.
void bump(std::atomic<std::uint64_t>& c, std::uint64_t by = 1) {
  c.store(c.load(std::memory_order_relaxed) + by, std::memory_order_relaxed);
}

// Sleeps to the absolute CLOCK_MONOTONIC instant due_ns. False when a signal interrupted the sleep and
// stop was set meanwhile.
bool sleep_until(std::int64_t due_ns, const std::atomic<bool>& stop) {
  const timespec ts = to_timespec(due_ns);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    // A signal (SIGINT, SIGTERM) interrupted the sleep: its handler may have asked us to stop.
    if (stop.load(std::memory_order_acquire)) return false;
  }
  return true;
}

// Due instants of the grid that passed by end, from next_due on: 0 when the cycle ended in time.
std::int64_t missed_instants(std::int64_t next_due, std::int64_t end, std::int64_t period) {
  return end >= next_due ? (end - next_due) / period + 1 : 0;
}

}  // namespace

std::int64_t monotonic_now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

std::int64_t realtime_at_ns(std::int64_t monotonic_ns) noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  const std::int64_t realtime_now = static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
  return realtime_now - (monotonic_now_ns() - monotonic_ns);
}

std::optional<std::string> RunnerConfig::validate() const {
  // 10 us .. 1 s: below 10 us the wake-up latency of any Linux kernel exceeds the period.
  if (period_ns < 10'000 || period_ns > kNsPerS)
    return "rt.period_ns = " + std::to_string(period_ns) + ": allowed 10000..1000000000 (10 us .. 1 s)";
  if (overrun_fault_count < 1 || overrun_fault_count > 1000)
    return "rt.overrun_fault_count = " + std::to_string(overrun_fault_count) + ": allowed 1..1000";
  if (!(slip_factor >= 1.0 && slip_factor <= 10.0))
    return "rt.slip_factor = " + std::to_string(slip_factor) + ": allowed 1.0..10.0";
  return rt.validate();
}

FixedRateRunner::FixedRateRunner(const RunnerConfig& cfg, CycleTask& task) : cfg_(cfg), task_(task) {
  if (const auto err = cfg.validate()) throw std::invalid_argument(*err);
  stats_.period_ns.store(cfg.period_ns, std::memory_order_relaxed);
}

void FixedRateRunner::run(const std::atomic<bool>& stop) {
  prepare();
  loop(stop);
}

RtSetupReport FixedRateRunner::prepare() { return setup_.apply(cfg_.rt); }

void FixedRateRunner::count_overrun(CycleInfo& info, std::uint64_t overruns) {
  bump(stats_.overruns);
  ++info.consecutive_overruns;
  if (info.consecutive_overruns != cfg_.overrun_fault_count) return;
  info.overrun_fault = true;
  info.overruns = overruns;
  fault_.store(true, std::memory_order_release);
  bump(stats_.overrun_faults);
  task_.on_overrun_fault(info);
}

void FixedRateRunner::loop(const std::atomic<bool>& stop) {
  const std::int64_t period = cfg_.period_ns;
  const auto slip_ns = static_cast<std::int64_t>(cfg_.slip_factor * static_cast<double>(period));
  CycleInfo info;
  std::uint64_t overruns = 0;
  std::uint64_t slips = 0;
  std::uint64_t skipped = 0;
  std::int64_t prev_wake = 0;
  std::int64_t due = monotonic_now_ns() + period;

  while (!stop.load(std::memory_order_acquire)) {
    if (cfg_.max_cycles != 0 && info.index >= cfg_.max_cycles) break;
    if (!sleep_until(due, stop)) return;
    const std::int64_t wake = monotonic_now_ns();

    info.scheduled_ns = due;
    info.now_ns = wake;
    info.wake_latency_ns = wake - due;
    stats_.wake_latency.add(info.wake_latency_ns);
    if (info.index > 0 && wake - prev_wake > slip_ns) {
      ++slips;
      bump(stats_.slips);
    }
    prev_wake = wake;
    info.overruns = overruns;
    info.slips = slips;
    info.skipped = skipped;

    task_.cycle(info);

    const std::int64_t end = monotonic_now_ns();
    const std::int64_t compute = end - wake;
    stats_.compute.add(compute);
    bump(stats_.cycles);
    if (compute > period) {
      count_overrun(info, ++overruns);
    } else {
      info.consecutive_overruns = 0;
    }

    // Next instant of the grid; instants that passed while this cycle ran are skipped, not run late.
    due += period;
    if (const std::int64_t missed = missed_instants(due, end, period); missed > 0) {
      due += missed * period;
      skipped += static_cast<std::uint64_t>(missed);
      bump(stats_.skipped, static_cast<std::uint64_t>(missed));
    }
    info.last_compute_ns = compute;
    ++info.index;
  }
}

}  // namespace ema::firmware::rt
