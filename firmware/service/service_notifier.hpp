// The systemd service manager's notification protocol (sd_notify(3)), fed from outside the loop.
//
// A thread of its own (SCHED_OTHER, never the real-time one) reads what the loop thread publishes in
// atomics, its cycle counter and the supervisor's state, and tells the service manager:
//   READY=1     once, when the supervisor first leaves waiting-for-drivers: every driver answered (or a
//               fault latched first: the controller is up, holds the safe state until an operator reset,
//               and STATUS names the fault; a service that never became ready would be killed and
//               restarted by the start timeout instead of reporting it);
//   STATUS=...  the supervisor's state and latched faults, whenever they change;
//   WATCHDOG=1  every half watchdog period (WATCHDOG_USEC), and only when the loop's cycle counter
//               advanced since the previous ping: a loop that stopped cycling stops the pings, and the
//               service manager kills and restarts the controller (which comes up disarmed);
//   STOPPING=1  from stop(), at shutdown.
// The loop thread only stores into atomics: no system call, no lock. Without NOTIFY_SOCKET (not started
// by systemd) every sd_notify is a no-op and the thread only reads the atomics.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>

namespace ema::firmware::service {

/// What the loop thread publishes for the notifier. Written by the real-time thread once per cycle
/// (relaxed stores, lock-free), read by the notifier thread.
struct LoopProgress {
  std::atomic<std::uint64_t> cycles{0};  ///< cycles the loop completed
  std::atomic<std::uint8_t> state{0};    ///< SupervisorState
  std::atomic<std::uint32_t> faults{0};  ///< latched FaultBits
};
static_assert(std::atomic<std::uint64_t>::is_always_lock_free && std::atomic<std::uint32_t>::is_always_lock_free,
              "the loop thread must publish without a lock");

class ServiceNotifier {
 public:
  /// [ns] how often the thread looks at the loop's state for READY and STATUS.
  static constexpr std::int64_t kStatusPollNs = 20'000'000;

  /// Reads WATCHDOG_USEC (sd_watchdog_enabled) and starts the thread. Start-up only.
  explicit ServiceNotifier(const LoopProgress& progress);
  ~ServiceNotifier();
  ServiceNotifier(const ServiceNotifier&) = delete;
  ServiceNotifier& operator=(const ServiceNotifier&) = delete;

  /// Sends STOPPING=1 and ends the thread. Shutdown only; idempotent.
  void stop();

  /// [ns] between watchdog pings: half of WATCHDOG_USEC; 0 when the service manager set no watchdog.
  std::int64_t ping_interval_ns() const { return ping_interval_ns_; }

 private:
  void run();
  void publish_status(std::uint8_t state, std::uint32_t faults);

  const LoopProgress& progress_;
  std::int64_t ping_interval_ns_ = 0;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace ema::firmware::service
