// The figures a control engineer reads after a run, and the authority verdict (docs/physics.md section 4).
#pragma once

#include "hal/telemetry.hpp"

#include <cstdint>
#include <string>

namespace ema::firmware {

struct RunSummary {
  std::uint64_t cycles = 0;           ///< cycles in closed loop
  double rms_error_m = 0.0;           ///< [m] RMS of |y_d - y| over the closed-loop cycles
  double max_error_m = 0.0;           ///< [m]
  double final_error_m = 0.0;         ///< [m] at the last cycle
  double max_u_tpm = 0.0;             ///< [T/m] largest applied |u|
  double saturated_fraction = 0.0;    ///< [1] share of cycles at the cap or a current limit
  double infeasible_fraction = 0.0;   ///< [1] share of cycles where holding the reference needs more than the cap
  double max_relative_speed_mps = 0.0;  ///< [m/s] authority at the cap (configuration)
  double peak_flow_estimate_mps = 0.0;  ///< [m/s] largest |flow estimate| seen
  bool authority_lost = false;
  std::string verdict;                ///< "feasible" or "authority lost: <reason>"
  std::uint32_t fault_flags = 0;
};

/// Accumulates a RunSummary cycle by cycle. The position is the true one in simulation (honest tracking
/// error), the estimate on hardware.
class SummaryAccumulator {
 public:
  /// Authority is judged lost when more than this share of cycles saturate or are infeasible.
  static constexpr double kLostShare = 0.05;

  explicit SummaryAccumulator(double max_relative_speed_mps) { s_.max_relative_speed_mps = max_relative_speed_mps; }

  void add(const hal::TelemetryRecord& r, const control::AxisVector& position_m);
  RunSummary finish() const;

 private:
  RunSummary s_;
  double sum_sq_ = 0.0;
  std::uint64_t saturated_ = 0;
  std::uint64_t infeasible_ = 0;
};

/// Prints the summary as aligned lines.
std::string format_summary(const RunSummary& s);

}  // namespace ema::firmware
