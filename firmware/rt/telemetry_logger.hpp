// The consumer side of the telemetry ring: a lower-priority thread that drains it into a writer.
#pragma once

#include "firmware/rt/spsc_ring.hpp"

#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <thread>
#include <utility>

namespace ema::firmware::rt {

/// Where drained records go (a CSV file, a socket, a test's vector). Called on the logger thread only,
/// so it may block and allocate.
template <typename T>
class RecordWriter {
 public:
  virtual ~RecordWriter() = default;
  virtual void write(const T& r) = 0;
  /// Called after each batch and at stop.
  virtual void flush() {}
};

/// Pops up to max records in FIFO order and hands each to f(const T&); returns how many. Consumer thread.
template <typename T, std::size_t N, typename F>
std::size_t drain(SpscRing<T, N>& ring, F&& f, std::size_t max = std::numeric_limits<std::size_t>::max()) {
  T r{};
  std::size_t n = 0;
  while (n < max && ring.try_pop(r)) {
    f(static_cast<const T&>(r));
    ++n;
  }
  return n;
}

struct TelemetryLoggerConfig {
  std::chrono::milliseconds poll_interval{10};  ///< sleep between drains (the loop never signals us)
};

/// Owns a thread that drains ring into writer every poll interval, at SCHED_OTHER whatever the policy of
/// the thread that starts it (so it never competes with the loop). The loop thread is the ring's only
/// producer and never waits for this thread: a full ring drops records (SpscRing::dropped()).
template <typename T, std::size_t N>
class TelemetryLogger {
 public:
  TelemetryLogger(SpscRing<T, N>& ring, RecordWriter<T>& writer, TelemetryLoggerConfig cfg = {})
      : ring_(ring), writer_(writer), cfg_(cfg) {}
  ~TelemetryLogger() { stop(); }
  TelemetryLogger(const TelemetryLogger&) = delete;
  TelemetryLogger& operator=(const TelemetryLogger&) = delete;

  /// Called on the logger thread after each drain (e.g. to log snapshot() of the loop's statistics).
  void set_on_poll(std::function<void()> f) { on_poll_ = std::move(f); }

  /// Starts the thread. Start-up only; not from the real-time thread.
  void start() {
    if (thread_.joinable()) return;
    stop_.store(false, std::memory_order_relaxed);
    thread_ = std::thread([this] { run(); });
  }

  /// Stops the thread, then drains what is left and flushes the writer. Idempotent.
  void stop() {
    if (!thread_.joinable()) return;
    stop_.store(true, std::memory_order_release);
    thread_.join();
  }

  /// Records handed to the writer so far. Any thread.
  std::uint64_t written() const { return written_.load(std::memory_order_relaxed); }

 private:
  void run() {
    sched_param sp{};
    sp.sched_priority = 0;
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);  // always permitted: it lowers the policy
    const auto write_one = [this](const T& r) { writer_.write(r); };
    while (!stop_.load(std::memory_order_acquire)) {
      if (const std::size_t n = drain(ring_, write_one); n > 0) {
        written_.fetch_add(n, std::memory_order_relaxed);
        writer_.flush();
      }
      if (on_poll_) on_poll_();
      std::this_thread::sleep_for(cfg_.poll_interval);
    }
    written_.fetch_add(drain(ring_, write_one), std::memory_order_relaxed);
    writer_.flush();
    if (on_poll_) on_poll_();
  }

  SpscRing<T, N>& ring_;
  RecordWriter<T>& writer_;
  TelemetryLoggerConfig cfg_;
  std::function<void()> on_poll_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> written_{0};
  std::thread thread_;
};

}  // namespace ema::firmware::rt
