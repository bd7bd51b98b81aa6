// When an injected fault of the emulated bench is in force: a list of half-open spans of bench time.
// A fault given by option from T on is one span [T, never); a schedule (bench/fault_schedule.hpp) gives
// many, each ending, so that one run can hold a fault, the recovery from it and the next fault.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

namespace ema::bench {

inline constexpr std::int64_t kNeverNs = std::numeric_limits<std::int64_t>::max();

/// One span [from_ns, to_ns) of bench time; value is what the fault needs beyond its span (the offset's
/// shift in metres), 0 otherwise.
struct FaultWindow {
  std::int64_t from_ns = 0;
  std::int64_t to_ns = kNeverNs;
  double value = 0.0;
  bool contains(std::int64_t t_ns) const { return t_ns >= from_ns && t_ns < to_ns; }
};

using FaultWindows = std::vector<FaultWindow>;

/// The span holding t_ns, or nullptr. A few spans at most per fault: a linear scan.
inline const FaultWindow* window_at(const FaultWindows& w, std::int64_t t_ns) {
  for (const FaultWindow& x : w)
    if (x.contains(t_ns)) return &x;
  return nullptr;
}

/// [s] seconds of bench time to ns, kNeverNs for infinity.
inline std::int64_t bench_ns(double t_s) {
  return t_s >= 9.2e9 ? kNeverNs : static_cast<std::int64_t>(t_s * 1e9);
}

}  // namespace ema::bench
