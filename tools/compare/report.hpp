// Writing the comparison: the CSV the plot script reads and the Markdown table (docs/comparison.md).
#pragma once

#include "tools/compare/matrix.hpp"

#include <string>
#include <vector>

namespace ema::compare {

/// What the report says about how it was made.
struct RunInfo {
  std::string machine;       ///< CPU model and core count
  int workers = 1;           ///< threads used
  double wall_s = 0.0;       ///< [s] wall-clock time of the matrix
  std::string command;       ///< how to rerun
};

/// One row per run. Throws std::runtime_error naming the path when it cannot be written.
void write_csv(const std::string& path, const std::vector<Result>& results);

/// The Markdown report: setup, PID design, verdicts, headline, one table per (axes, flow), the heart-rate
/// table and the EKF's consistency per cell.
/// base1d supplies the tuning figures (GLC gains, PID gains). Throws std::runtime_error naming the path.
void write_markdown(const std::string& path, const std::vector<Result>& results, const std::vector<HeartResult>& heart,
                    const std::vector<Verdict>& verdicts, const firmware::Scenario& base1d, const RunInfo& info);

/// "RMS 9.5 um, max 113 um, at the cap 0.0 %" for one run.
std::string figures(const Result& r);

/// CPU model name from /proc/cpuinfo and the hardware thread count; "unknown" when unreadable.
std::string machine_description();

}  // namespace ema::compare
