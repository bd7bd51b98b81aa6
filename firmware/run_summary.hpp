// What a run did, as the engineer who signs it off reads it: one verdict derived from every cycle of the
// run, faults included, with its reason, and the figures behind it (docs/physics.md section 4 for the
// authority). The same on both HALs; on the CAN HAL the position is the estimate (there is no truth).
#pragma once

#include "hal/telemetry.hpp"

#include <cstdint>
#include <string>

namespace ema::firmware {

/// The one verdict of a run, in the order in which they win when several apply.
enum class Verdict : std::uint8_t {
  kFaulted,         ///< a fault latched at any time of the run
  kUnstableTuning,  ///< the run used a tuning that fails Routh-Hurwitz (allowed by override)
  kInterrupted,     ///< SIGINT/SIGTERM ended the run before its end
  kNeverArmed,      ///< no closed-loop cycle
  kAuthorityLost,   ///< more than kLostShare of the closed-loop cycles at a limit, or holding needed more
  kTracked,         ///< none of the above: every closed-loop cycle within the stated error
};

const char* to_string(Verdict v);

/// The process exit status of a run with verdict v (README.md, Running; ema-controller --help).
int exit_status(Verdict v);

/// What the arming needed and did not have in a cycle (TelemetryRecord::arm_blockers).
enum ArmBlockers : std::uint8_t {
  kArmDrivers = 1u << 0,    ///< not every driver alive, operational and without an emergency
  kArmPosition = 1u << 1,   ///< no fresh, finite position inside the workspace
  kArmEstimator = 1u << 2,  ///< the estimator not started or unhealthy
  kArmDeadman = 1u << 3,    ///< the deadman not held (or the joystick silent)
};

/// What limited a closed-loop cycle's gradient (TelemetryRecord::limited_by).
enum LimitedBy : std::uint8_t {
  kLimitedByCap = 1u << 0,      ///< the gradient cap
  kLimitedByCurrent = 1u << 1,  ///< a coil's current limit (the whole vector scaled down)
};

struct RunSummary {
  Verdict verdict = Verdict::kNeverArmed;
  std::string reason;                 ///< why, in one sentence with its figures
  std::uint64_t cycles = 0;           ///< every cycle of the run
  std::uint64_t closed_loop_cycles = 0;  ///< tracking and hold
  double run_s = 0.0;                 ///< [s] loop time of the last cycle
  // Errors |y_d - y|: over the closed-loop cycles, and over every cycle from the first arming to the end
  // (after a disarm or a fault y_d stays where it was last commanded, so a robot carried away shows).
  double rms_error_m = 0.0;           ///< [m] closed-loop cycles
  double max_error_m = 0.0;           ///< [m] closed-loop cycles
  double run_rms_error_m = 0.0;       ///< [m] whole run from the first arming
  double run_max_error_m = 0.0;       ///< [m] whole run from the first arming
  double final_error_m = 0.0;         ///< [m] the last row's
  double max_u_tpm = 0.0;             ///< [T/m] largest applied |u|
  double saturated_fraction = 0.0;    ///< [1] share of closed-loop cycles at the cap or a current limit
  double cap_fraction = 0.0;          ///< [1] share of closed-loop cycles the cap limited
  double current_limit_fraction = 0.0;  ///< [1] share of closed-loop cycles a current limit limited
  double infeasible_fraction = 0.0;   ///< [1] share of closed-loop cycles where holding needed more than the cap
  double max_relative_speed_mps = 0.0;  ///< [m/s] authority at the cap (configuration)
  double peak_flow_estimate_mps = 0.0;  ///< [m/s] largest |flow estimate| seen
  bool authority_lost = false;
  std::uint32_t fault_flags = 0;      ///< every fault bit latched at any time of the run
  double first_fault_s = -1.0;        ///< [s] loop time the first fault latched; -1: none
  double moved_after_fault_m = 0.0;   ///< [m] largest |y - y at the first fault| after it
  std::uint8_t arm_blockers = 0;      ///< never armed: what arming lacked in the last cycle
  bool interrupted = false;
  bool unstable_tuning = false;
};

/// Accumulates a RunSummary cycle by cycle from the loop's records. The position is the true one in
/// simulation (honest tracking error), the estimate on the board.
class SummaryAccumulator {
 public:
  /// Authority is judged lost when more than this share of closed-loop cycles saturate or are infeasible.
  static constexpr double kLostShare = 0.05;

  SummaryAccumulator(double max_relative_speed_mps, bool unstable_tuning);

  /// One cycle. Called on the thread that consumes the records (the logger's on the board).
  void add(const hal::TelemetryRecord& r, const control::AxisVector& position_m);
  /// The run was ended by SIGINT/SIGTERM.
  void mark_interrupted() { s_.interrupted = true; }
  RunSummary finish() const;

 private:
  void judge(RunSummary& s) const;

  RunSummary s_;
  double sum_sq_ = 0.0;
  double run_sum_sq_ = 0.0;
  std::uint64_t run_cycles_ = 0;  ///< cycles from the first arming on
  bool armed_once_ = false;
  std::uint64_t saturated_ = 0, capped_ = 0, current_limited_ = 0, infeasible_ = 0;
  control::AxisVector position_at_fault_m_ = control::AxisVector::Zero();
};

/// The summary as aligned lines, ending with the verdict and its reason.
std::string format_summary(const RunSummary& s);

/// The summary as one JSON object (--summary-json), the same fields as format_summary().
std::string summary_json(const RunSummary& s);

/// Writes summary_json(s) to path; false when the file cannot be opened or written completely.
bool write_summary_json(const std::string& path, const RunSummary& s);

}  // namespace ema::firmware
