// Seeded fault injection on CAN frames between the bus and the emulated nodes: drop, delay, repeat or
// corrupt a share of the end-to-end protected frames (setpoints as the nodes receive them, heartbeat,
// status and emergency frames as the nodes send them), or corrupt the CRC of every one of them in spans
// of bench time (bursts, bench/fault_window.hpp). SYNC and NMT carry no CRC and are left alone: a
// corrupted SYNC is not detectable by design, so injecting it would test nothing the protocol promises.
#pragma once

#include "bench/fault_window.hpp"
#include "drivers/can/frame.hpp"

#include <cstdint>
#include <deque>
#include <random>
#include <vector>

namespace ema::bench {

struct FrameFaultConfig {
  double drop_share = 0.0;     ///< [1] frames removed
  double repeat_share = 0.0;   ///< [1] frames delivered twice, back to back
  double corrupt_share = 0.0;  ///< [1] frames with one payload bit flipped
  double delay_share = 0.0;    ///< [1] frames held back by delay_ns
  std::int64_t delay_ns = 2'000'000;
  /// every protected frame passed in one of these spans has its CRC byte inverted
  FaultWindows bursts;
  std::uint64_t seed = 1;
  bool any() const {
    return drop_share > 0 || repeat_share > 0 || corrupt_share > 0 || delay_share > 0 || !bursts.empty();
  }
};

struct FrameFaultCounters {
  std::uint64_t frames = 0;  ///< protected frames seen
  std::uint64_t dropped = 0;
  std::uint64_t repeated = 0;
  std::uint64_t corrupted = 0;
  std::uint64_t delayed = 0;
  std::uint64_t burst_corrupted = 0;  ///< CRC inverted in a burst (not in corrupted)
};

/// True for frames whose end-to-end protection a receiver checks (setpoints, heartbeat, status, EMCY).
bool e2e_protected(const drivers::can::Frame& f);

class FrameFaultInjector {
 public:
  explicit FrameFaultInjector(const FrameFaultConfig& c) : c_(c), rng_(c.seed) {}

  /// Passes f at now_ns: appends what is delivered now (0, 1 or 2 frames) to out; delayed frames come out
  /// of due() later. In a burst every protected frame goes out at once with its CRC inverted;
  /// otherwise at most one fault per frame, drawn in the order drop, corrupt, repeat, delay.
  void pass(const drivers::can::Frame& f, std::int64_t now_ns, std::vector<drivers::can::Frame>& out);
  /// Appends the delayed frames due at now_ns to out.
  void due(std::int64_t now_ns, std::vector<drivers::can::Frame>& out);

  const FrameFaultCounters& counters() const { return n_; }

 private:
  struct Held {
    std::int64_t due_ns;
    drivers::can::Frame frame;
  };
  FrameFaultConfig c_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> u_{0.0, 1.0};
  std::deque<Held> held_;
  FrameFaultCounters n_{};
};

}  // namespace ema::bench
