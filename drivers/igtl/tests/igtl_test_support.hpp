// Helpers of the OpenIGTLink tests: a source on loopback and a wait that polls it as the loop would.
#pragma once

#include "drivers/igtl/igtl_position_source.hpp"

#include <chrono>
#include <functional>
#include <thread>
#include <vector>

namespace ema::drivers::igtl::testing {

/// Server-role options on 127.0.0.1, a kernel-picked port, TRANSFORM, identity frame in millimetres,
/// stamps on this host's CLOCK_MONOTONIC with the loop's epoch at 0.
inline IgtlSourceOptions loopback_server(int axes = 3) {
  IgtlSourceOptions o;
  o.link.role = LinkRole::kServer;
  o.link.port = 0;
  o.axes = axes;
  o.clock = clock_sync::ClockMode::kSame;
  return o;
}

/// Polls every millisecond (as a 1 kHz loop would) until done(collected) or timeout_s; returns whether
/// done held.
inline bool poll_until(hal::PositionSource& s, std::vector<control::PositionMeasurement>& collected,
                       const std::function<bool(const std::vector<control::PositionMeasurement>&)>& done,
                       double timeout_s = 5.0) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < until) {
    if (auto m = s.poll()) collected.push_back(*m);
    if (done(collected)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return done(collected);
}

}  // namespace ema::drivers::igtl::testing
