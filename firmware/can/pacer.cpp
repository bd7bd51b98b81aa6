#include "firmware/can/pacer.hpp"

#include <cerrno>
#include <ctime>

namespace ema::firmware::can {

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}

void Pacer::wait_next() {
  next_ns_ += period_ns_;
  const std::int64_t now = monotonic_ns();
  if (now >= next_ns_) {
    ++overruns_;
    if (now - next_ns_ >= period_ns_) {
      const std::int64_t missed = (now - next_ns_) / period_ns_;
      slips_ += static_cast<std::uint64_t>(missed);
      next_ns_ += missed * period_ns_;
    }
    return;
  }
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(next_ns_ / 1'000'000'000LL);
  ts.tv_nsec = static_cast<long>(next_ns_ % 1'000'000'000LL);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace ema::firmware::can
