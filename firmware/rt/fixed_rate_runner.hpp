// The fixed-rate runner: wakes at absolute instants on CLOCK_MONOTONIC, runs one cycle, measures it.
#pragma once

#include "firmware/rt/latency_histogram.hpp"
#include "firmware/rt/rt_setup.hpp"

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>

namespace ema::firmware::rt {

/// What the runner knows about the cycle it is starting; handed to the task every cycle.
struct CycleInfo {
  std::uint64_t index = 0;          ///< cycles run before this one
  std::int64_t scheduled_ns = 0;    ///< [ns] CLOCK_MONOTONIC instant this cycle was due
  std::int64_t now_ns = 0;          ///< [ns] CLOCK_MONOTONIC instant the thread woke
  std::int64_t wake_latency_ns = 0; ///< [ns] now_ns - scheduled_ns
  std::int64_t last_compute_ns = 0; ///< [ns] compute time of the previous cycle
  std::uint64_t overruns = 0;       ///< cycles so far whose compute exceeded the period
  std::uint64_t slips = 0;          ///< wake-ups so far more than slip_factor periods after the previous one
  std::uint64_t skipped = 0;        ///< due instants passed during overruns and not run
  int consecutive_overruns = 0;     ///< current run of overrunning cycles
  bool overrun_fault = false;       ///< latched once consecutive_overruns reached the configured limit
};

/// The work of one cycle.
class CycleTask {
 public:
  virtual ~CycleTask() = default;
  /// Called once per period from the real-time thread; must not block or allocate.
  virtual void cycle(const CycleInfo& info) = 0;
  /// Called from the real-time thread when a burst of consecutive overruns reaches the configured limit
  /// (once per burst; the fault stays latched in CycleInfo::overrun_fault). Must not block or allocate.
  virtual void on_overrun_fault(const CycleInfo& info) { (void)info; }
};

/// Adapts any callable `void(const CycleInfo&)` held by reference: no std::function, no allocation.
template <typename F>
class CallableTask final : public CycleTask {
 public:
  explicit CallableTask(F& f) : f_(f) {}
  void cycle(const CycleInfo& info) override { f_(info); }

 private:
  F& f_;
};

struct RunnerConfig {
  std::int64_t period_ns = 1'000'000;  ///< [ns] cycle period (1 kHz default)
  int overrun_fault_count = 3;         ///< consecutive overruns that are a fault
  double slip_factor = 1.2;            ///< a wake-up this many periods after the previous one is a slip
  std::uint64_t max_cycles = 0;        ///< stop after this many cycles; 0 runs until the stop flag
  RtSetupConfig rt;                    ///< real-time set-up applied by run()

  /// Empty when valid; otherwise "<field> = <value>: allowed <range>".
  std::optional<std::string> validate() const;
};

/// Counters and histograms of a run. Written by the real-time thread, readable from any thread while it
/// runs (every field is a lock-free atomic; histograms only grow).
struct LoopStats {
  std::atomic<std::uint64_t> cycles{0};
  std::atomic<std::uint64_t> overruns{0};
  std::atomic<std::uint64_t> slips{0};
  std::atomic<std::uint64_t> skipped{0};
  std::atomic<std::uint64_t> overrun_faults{0};  ///< bursts that reached the fault limit
  std::atomic<std::int64_t> period_ns{0};
  LatencyHistogram wake_latency;  ///< actual wake - due instant
  LatencyHistogram compute;       ///< end of the cycle's work - wake
};

/// Runs a CycleTask at a fixed rate on the calling thread.
///
/// The due instants form a grid t0 + k period on CLOCK_MONOTONIC; the thread sleeps with
/// clock_nanosleep(TIMER_ABSTIME) to each one, so errors never accumulate. A cycle whose compute time
/// exceeds the period is an overrun; due instants that passed meanwhile are skipped (counted), and the
/// runner resumes at the next instant of the grid instead of running late cycles back to back.
/// After apply(), the loop makes no system call other than clock_nanosleep and clock_gettime (normally
/// a vDSO call) and allocates nothing.
class FixedRateRunner {
 public:
  /// cfg must be valid (validate()); throws std::invalid_argument with the message otherwise.
  FixedRateRunner(const RunnerConfig& cfg, CycleTask& task);
  FixedRateRunner(const FixedRateRunner&) = delete;
  FixedRateRunner& operator=(const FixedRateRunner&) = delete;

  /// prepare() then loop(). Returns when stop is set (checked every cycle, and when a signal interrupts
  /// the sleep) or after max_cycles.
  void run(const std::atomic<bool>& stop);

  /// Real-time set-up of the calling thread (RtSetup::apply); warnings as configured. Start-up only.
  RtSetupReport prepare();
  /// The loop itself, on the calling thread.
  void loop(const std::atomic<bool>& stop);

  const LoopStats& stats() const { return stats_; }
  /// True once a burst of consecutive overruns reached the limit. Any thread.
  bool overrun_fault() const { return fault_.load(std::memory_order_acquire); }
  const RunnerConfig& config() const { return cfg_; }

 private:
  /// Counts an overrunning cycle (overruns: the run's total with it) and, when the burst reaches the
  /// fault limit, latches the fault and tells the task.
  void count_overrun(CycleInfo& info, std::uint64_t overruns);

  RunnerConfig cfg_;
  CycleTask& task_;
  RtSetup setup_;
  LoopStats stats_;
  std::atomic<bool> fault_{false};
};

/// [ns] CLOCK_MONOTONIC now.
std::int64_t monotonic_now_ns() noexcept;

/// [ns] The CLOCK_REALTIME instant (what a candump capture is stamped with) of a CLOCK_MONOTONIC one, an
/// epoch taken earlier: for joining logs, never for timing.
std::int64_t realtime_at_ns(std::int64_t monotonic_ns) noexcept;

}  // namespace ema::firmware::rt
