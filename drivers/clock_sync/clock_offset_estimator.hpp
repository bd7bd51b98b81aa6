// Online estimate of a remote clock (a tracking computer's) against the controller's CLOCK_MONOTONIC, from
// (remote timestamp, local arrival time) pairs: a lower-envelope fit over a window (docs/clock-sync.md).
//
// Every pair satisfies local = offset + (1 + drift) * remote + delay with delay >= d_min >= 0, the
// one-way network and software delay. The points (remote, local - remote) therefore lie on or above the
// line offset + drift * remote + d_min; the estimate is the line under every point of the window that is
// highest at the window's mean remote time (the linear program of Moon, Skelly and Towsley, 1999), whose
// solution is the lower convex hull's edge over that mean. It maps a remote instant to the local one
// plus d_min: the minimum one-way delay cannot be told from the offset with stamps sent one way.
//
// Pure: no OS headers, fixed storage, no allocation after construction; add() and to_local_ns() may run
// on the real-time thread (O(window) per add()).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace ema::drivers::clock_sync {

/// Limits of the estimate.
struct ClockSyncOptions {
  /// Largest drift accepted between the two clocks; a fitted slope beyond it is clamped to it
  /// (crystal oscillators are within +/-100 ppm; a steeper envelope is delay jitter, not drift).
  double max_drift = 100e-6;
  /// [ns] A pair this far below the envelope, or this many consecutive pairs this far above it, is a
  /// step of the remote clock (adjusted by NTP or an operator): the window restarts from the new pairs.
  std::int64_t step_threshold_ns = 50'000'000;
  /// Consecutive pairs above the envelope by more than step_threshold_ns that confirm the remote clock
  /// was set back, provided their arrivals span at least half the time their stamps do (a receiver that
  /// stalled gets its late pairs in a burst instead).
  int step_confirm_pairs = 8;
};

/// Why the last add() did what it did.
enum class ClockEvent : std::uint8_t {
  kAdded,         ///< the pair joined the window
  kStepAhead,  ///< local - remote fell below the envelope by the threshold (remote set ahead): restarted
  kStepBack,   ///< remote time went back, or step_confirm_pairs pairs rose above by the threshold: restarted
  kSuspect,       ///< above the envelope by more than the threshold, not yet confirmed: held out of the fit
};

/// The lower-envelope estimator. Window: the newest kWindow pairs.
class ClockOffsetEstimator {
 public:
  static constexpr std::size_t kWindow = 256;

  explicit ClockOffsetEstimator(const ClockSyncOptions& options = {}) : options_(options) {}

  /// Adds a pair: remote_ns on the remote clock, local_ns the arrival on the local clock.
  /// Does not block or allocate.
  ClockEvent add(std::int64_t remote_ns, std::int64_t local_ns);

  /// True once a pair has been added.
  bool valid() const { return count_ > 0; }
  /// [ns] remote_ns mapped to the local clock (plus the minimum one-way delay). Requires valid().
  /// Does not block or allocate.
  std::int64_t to_local_ns(std::int64_t remote_ns) const;
  /// [1] Fitted drift (d local / d remote - 1).
  double drift() const { return slope_; }
  /// [ns] local - remote at remote_ns, by the fit.
  std::int64_t offset_ns(std::int64_t remote_ns) const { return to_local_ns(remote_ns) - remote_ns; }
  /// Pairs in the window.
  std::size_t size() const { return count_; }
  /// Window restarts by steps since construction.
  std::uint64_t steps() const { return steps_; }
  /// Pairs held out as unconfirmed forward steps.
  std::uint64_t suspects() const { return suspects_; }

 private:
  struct Pair {
    std::int64_t remote_ns;
    std::int64_t offset_ns;  ///< local - remote
  };
  void restart();
  void push(const Pair& p);
  void fit();
  /// [ns] The envelope's local - remote at remote_ns (double, relative to the reference).
  double envelope_at(std::int64_t remote_ns) const;
  const Pair& at(std::size_t i) const { return ring_[(head_ + i) % kWindow]; }

  ClockSyncOptions options_;
  std::array<Pair, kWindow> ring_{};
  std::array<Pair, kWindow> pending_{};  ///< unconfirmed forward-step pairs
  std::array<std::size_t, kWindow> hull_{};
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  int pending_count_ = 0;
  // The fitted line: offset(remote) = ref_offset_ns_ + intercept_ns_ + slope_ * (remote - ref_remote_ns_).
  std::int64_t ref_remote_ns_ = 0;
  std::int64_t ref_offset_ns_ = 0;
  double intercept_ns_ = 0.0;
  double slope_ = 0.0;
  std::uint64_t steps_ = 0;
  std::uint64_t suspects_ = 0;
};

const char* to_string(ClockEvent e);

}  // namespace ema::drivers::clock_sync
