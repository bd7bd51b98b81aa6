// The soak's invariants, checked on every cycle of a segment from what the loop recorded and from what
// reached the coils (the simulated drivers' delivered setpoints), with arithmetic of its own: the gradient
// cap, each coil's current limit, zero current from the cycle after a fault latched, no non-finite value,
// every scheduled fault detected within its bound, the run tracking again before each injection, and no
// fault that nothing injected. docs/soak.md, "Invariants".
#pragma once

#include "control/types.hpp"
#include "firmware/log_row.hpp"
#include "firmware/sim/scenario.hpp"
#include "tools/soak/schedule.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace ema::soak {

/// [T/m] The requirement's cap on |u|: the hard limit of the gradient, stated here apart from the code
/// under test (control/gradient_cap.hpp has its own).
inline constexpr double kRequiredCapTpm = 1e-2;

/// The first invariant a run broke: which, where, and the value that broke it.
struct Violation {
  std::string invariant;  ///< cap, coil-limit, zero-current, non-finite, detection, re-arm, unscheduled-fault, csv, memory
  std::int64_t cycle = -1;  ///< cycle of the segment (-1: not a cycle's)
  double t_s = 0.0;         ///< [s] virtual time in the segment
  std::string what;         ///< the value and what it was held against
};

/// Per fault kind over a run.
struct KindStats {
  std::uint64_t injections = 0;
  std::uint64_t detections = 0;     ///< within the bound (kLatch: the bit latched; kHold: left tracking)
  double min_detect_s = 0.0;        ///< [s] injection to the detecting cycle, over the detections
  double max_detect_s = 0.0;
  double bound_s = 0.0;             ///< [s] the largest bound held against
  std::uint32_t latched_bits = 0;   ///< every fault bit latched while it was injected
};

/// Cycle ranges [first, last] of a segment whose column may carry a non-finite value because the fault
/// injected there is one (docs/soak.md, "Non-finite values").
using CycleRanges = std::vector<std::pair<std::int64_t, std::int64_t>>;

class CycleChecker {
 public:
  /// cfg: the scenario the segment runs (already scheduled()); plan: its injections.
  CycleChecker(const firmware::Scenario& cfg, const SegmentPlan& plan);

  /// Checks one cycle: the loop's row and the setpoints the coils were given in that cycle [A].
  std::optional<Violation> check(const firmware::LogRow& row, const control::CoilVector& delivered_a);
  /// After the last cycle: the run tracks again after the last reset.
  std::optional<Violation> finish() const;

  std::int64_t cycles() const { return cycle_; }
  std::uint64_t resets() const { return resets_; }    ///< operator resets the supervisor accepted
  std::uint64_t rearms() const { return rearms_; }    ///< tracking entered again after a fault or a hold
  const std::array<KindStats, kAllFaultKinds.size()>& stats() const { return stats_; }
  /// Where the velocity estimate (vhat) and the law's request (uraw) may be non-finite.
  const CycleRanges& vhat_exempt() const { return vhat_exempt_; }
  const CycleRanges& uraw_exempt() const { return uraw_exempt_; }

 private:
  struct Open {  // an injection from its start to the operator's reset
    Injection in;
    Expectation expect;
    bool detected = false;
  };
  std::optional<Violation> check_values(const firmware::LogRow& row, const control::CoilVector& delivered_a, double t_s);
  std::optional<Violation> check_reaction(const firmware::LogRow& row, const control::CoilVector& delivered_a, double t_s);
  Violation at(const char* invariant, double t_s, std::string what) const;
  static void extend(CycleRanges& r, std::int64_t cycle);

  const firmware::Scenario& cfg_;
  const SegmentPlan& plan_;
  double cap_tpm_;
  double period_s_;
  std::size_t next_ = 0;  ///< next injection of the plan to open
  std::vector<Open> open_;
  std::int64_t cycle_ = 0;
  std::uint8_t prev_state_ = 0;
  std::uint32_t prev_latched_ = 0;
  bool ever_tracked_ = false;
  bool uraw_stale_nan_ = false;  ///< the law last ran on an injected NaN estimate: its uraw is still logged
  std::uint64_t resets_ = 0;
  std::uint64_t rearms_ = 0;
  std::array<KindStats, kAllFaultKinds.size()> stats_{};
  CycleRanges vhat_exempt_, uraw_exempt_;
};

/// Adds a segment's figures into a run's.
void accumulate(std::array<KindStats, kAllFaultKinds.size()>& run, const std::array<KindStats, kAllFaultKinds.size()>& seg);

}  // namespace ema::soak
