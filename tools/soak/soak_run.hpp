// The soak run on the simulated HAL: the given scenarios in turn, one segment each (tools/soak/schedule.hpp),
// until the simulated time is reached; every cycle checked (cycle_checker.hpp), every segment's CSV
// written, re-read row by row (csv_check.hpp) and removed, the resident size compared between the
// reference point and the end. docs/soak.md.
#pragma once

#include "firmware/sim/sim_session.hpp"
#include "tools/soak/cycle_checker.hpp"

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace ema::soak {

struct SoakOptions {
  std::vector<std::string> scenarios;  ///< scenario files, played in turn
  double hours = 24.0;                 ///< [h] simulated time, at least
  std::uint64_t seed = 1;              ///< of the schedule and of the tracker's noise
  /// The fault kinds each segment injects, once each (tests narrow it to make short segments).
  std::vector<FaultKind> kinds{kAllFaultKinds.begin(), kAllFaultKinds.end()};
  std::string csv_dir = ".";           ///< where each segment's CSV is written while it is checked
  /// [h] the resident size's reference point: the first segment end at or after this much simulated
  /// time, or after half of the run when that is shorter
  double memory_reference_h = 1.0;
  double memory_tolerance = 0.01;      ///< the end's resident size within this fraction of the reference
  /// Tests only: a transport between the tracker and the loop (firmware/sim/sim_session.hpp).
  firmware::PositionRelay relay;
  /// When given and set (SIGINT/SIGTERM), the run ends after the segment in progress, reported as such.
  const std::atomic<bool>* stop = nullptr;
  /// Called with a line of progress after each simulated hour.
  std::function<void(const std::string&)> progress;
};

struct SoakReport {
  double simulated_s = 0.0;  ///< [s] virtual time run
  double wall_s = 0.0;       ///< [s] wall-clock time it took
  std::uint64_t segments = 0;
  std::uint64_t cycles = 0;  ///< every one checked
  std::uint64_t csv_files = 0;
  std::uint64_t csv_rows = 0;  ///< rows re-read and checked
  std::uint64_t resets = 0;
  std::uint64_t rearms = 0;
  std::array<KindStats, kAllFaultKinds.size()> kinds{};
  long rss_reference_kb = 0;       ///< [kB] VmRSS at the reference point
  double rss_reference_at_s = 0.0; ///< [s] simulated time of the reference point
  long rss_end_kb = 0;             ///< [kB] VmRSS at the end
  bool interrupted = false;  ///< stopped before the simulated time was reached
  std::optional<Violation> violation;  ///< the first invariant broken; the run stops there
  std::string where;                   ///< its segment: index, scenario file, seed
};

/// Runs the soak. Throws firmware::ConfigError for a scenario that does not load, std::runtime_error for
/// a CSV that cannot be written.
SoakReport run_soak(const SoakOptions& options);

/// The report as text: the figures, per fault kind the injections and the detection range against its
/// bound, and the verdict (the first violation, named).
std::string format_report(const SoakReport& r, const SoakOptions& options);

/// [kB] VmRSS of this process from /proc/self/status; 0 when it cannot be read.
long resident_kb();

}  // namespace ema::soak
