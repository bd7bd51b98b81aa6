#include "firmware/service/service_notifier.hpp"

#include "firmware/supervisor.hpp"

#include <systemd/sd-daemon.h>

#include <chrono>
#include <cstdio>
#include <ctime>

namespace ema::firmware::service {
namespace {

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

bool waiting(std::uint8_t state) {
  const auto s = static_cast<SupervisorState>(state);
  return s == SupervisorState::kBoot || s == SupervisorState::kWaitingForDrivers;
}

}  // namespace

ServiceNotifier::ServiceNotifier(const LoopProgress& progress) : progress_(progress) {
  std::uint64_t usec = 0;
  // > 0: the service manager expects pings (WATCHDOG_USEC set, and WATCHDOG_PID, if set, is this process).
  if (sd_watchdog_enabled(0, &usec) > 0) ping_interval_ns_ = static_cast<std::int64_t>(usec) * 1000 / 2;
  thread_ = std::thread([this] { run(); });
}

ServiceNotifier::~ServiceNotifier() { stop(); }

void ServiceNotifier::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_ && !thread_.joinable()) return;
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  sd_notify(0, "STOPPING=1\nSTATUS=stopping");
}

void ServiceNotifier::publish_status(std::uint8_t state, std::uint32_t faults) {
  char names[256];
  describe_faults(faults, names, sizeof names);
  sd_notifyf(0, "STATUS=supervisor %s, latched faults: %s", to_string(static_cast<SupervisorState>(state)),
             names);
}

void ServiceNotifier::run() {
  bool ready = false;
  int last_state = -1;
  std::uint32_t last_faults = 0;
  std::uint64_t cycles_at_ping = progress_.cycles.load(std::memory_order_relaxed);
  std::int64_t next_ping_ns = monotonic_ns();
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    const std::uint8_t state = progress_.state.load(std::memory_order_relaxed);
    const std::uint32_t faults = progress_.faults.load(std::memory_order_relaxed);
    if (state != last_state || faults != last_faults) {
      publish_status(state, faults);
      last_state = state;
      last_faults = faults;
    }
    if (!ready && !waiting(state)) {
      sd_notify(0, "READY=1");
      ready = true;
    }
    const std::int64_t now = monotonic_ns();
    if (ping_interval_ns_ > 0 && now >= next_ping_ns) {
      // A ping says the loop made progress since the previous one; a stalled loop gets none, and is
      // looked at again every status poll, so a loop that resumes is pinged at once.
      const std::uint64_t cycles = progress_.cycles.load(std::memory_order_relaxed);
      if (cycles != cycles_at_ping) {
        sd_notify(0, "WATCHDOG=1");
        cycles_at_ping = cycles;
        next_ping_ns = now + ping_interval_ns_;
      }
    }
    wake_.wait_for(lock, std::chrono::nanoseconds(kStatusPollNs), [this] { return stopping_; });
  }
}

}  // namespace ema::firmware::service
