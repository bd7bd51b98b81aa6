#include "firmware/run_summary.hpp"

#include "firmware/supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>

namespace ema::firmware {
namespace {

bool closed_loop(std::uint8_t state) {
  const auto st = static_cast<SupervisorState>(state);
  return st == SupervisorState::kTracking || st == SupervisorState::kHold;
}

std::string blockers_text(std::uint8_t b) {
  std::string out;
  auto add = [&out](const char* what) { out += (out.empty() ? "" : ", ") + std::string(what); };
  if (b & kArmDrivers) add("the drivers were not all alive and operational");
  if (b & kArmPosition) add("no fresh position inside the workspace");
  if (b & kArmEstimator) add("the estimator was not ready");
  if (b & kArmDeadman) add("the deadman was not held");
  return out.empty() ? "the run ended before the supervisor could arm" : out;
}

[[gnu::format(printf, 1, 2)]] std::string printf_text(const char* fmt, ...) {
  char buf[600];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, args);
  va_end(args);
  return buf;
}

}  // namespace

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::kFaulted: return "faulted";
    case Verdict::kUnstableTuning: return "unstable tuning";
    case Verdict::kInterrupted: return "interrupted";
    case Verdict::kNeverArmed: return "never armed";
    case Verdict::kAuthorityLost: return "authority lost";
    case Verdict::kTracked: return "tracked";
  }
  return "?";
}

int exit_status(Verdict v) {
  switch (v) {
    case Verdict::kTracked: return 0;
    case Verdict::kAuthorityLost: return 4;
    case Verdict::kFaulted: return 5;
    case Verdict::kNeverArmed: return 6;
    case Verdict::kUnstableTuning: return 7;
    case Verdict::kInterrupted: return 8;
  }
  return 1;
}

SummaryAccumulator::SummaryAccumulator(double max_relative_speed_mps, bool unstable_tuning) {
  s_.max_relative_speed_mps = max_relative_speed_mps;
  s_.unstable_tuning = unstable_tuning;
}

void SummaryAccumulator::add(const hal::TelemetryRecord& r, const control::AxisVector& position_m) {
  ++s_.cycles;
  s_.run_s = control::to_seconds(r.t_ns);
  if (r.fault_flags != 0 && s_.first_fault_s < 0.0) {
    s_.first_fault_s = s_.run_s;
    position_at_fault_m_ = position_m;
  }
  if (s_.first_fault_s >= 0.0)
    s_.moved_after_fault_m = std::max(s_.moved_after_fault_m, (position_m - position_at_fault_m_).norm());
  s_.fault_flags |= r.fault_flags;
  s_.max_u_tpm = std::max(s_.max_u_tpm, r.u_tpm.norm());
  s_.arm_blockers = r.arm_blockers;
  const bool closed = closed_loop(r.state);
  armed_once_ = armed_once_ || closed;
  if (!armed_once_) return;
  // From the first arming on, y_d is the reference last commanded (it stays put when the loop disarms).
  const double e = (r.yd_m - position_m).norm();
  ++run_cycles_;
  run_sum_sq_ += e * e;
  s_.run_max_error_m = std::max(s_.run_max_error_m, e);
  s_.final_error_m = e;
  if (!closed) return;
  ++s_.closed_loop_cycles;
  sum_sq_ += e * e;
  s_.max_error_m = std::max(s_.max_error_m, e);
  s_.peak_flow_estimate_mps = std::max(s_.peak_flow_estimate_mps, r.vfhat_mps.norm());
  if (r.saturated) ++saturated_;
  if (r.limited_by & kLimitedByCap) ++capped_;
  if (r.limited_by & kLimitedByCurrent) ++current_limited_;
  if (!r.authority_ok) ++infeasible_;
}

RunSummary SummaryAccumulator::finish() const {
  RunSummary s = s_;
  if (run_cycles_ > 0) s.run_rms_error_m = std::sqrt(run_sum_sq_ / static_cast<double>(run_cycles_));
  if (s.closed_loop_cycles > 0) {
    const double n = static_cast<double>(s.closed_loop_cycles);
    s.rms_error_m = std::sqrt(sum_sq_ / n);
    s.saturated_fraction = static_cast<double>(saturated_) / n;
    s.cap_fraction = static_cast<double>(capped_) / n;
    s.current_limit_fraction = static_cast<double>(current_limited_) / n;
    s.infeasible_fraction = static_cast<double>(infeasible_) / n;
    s.authority_lost = s.saturated_fraction > kLostShare || s.infeasible_fraction > kLostShare;
  }
  judge(s);
  return s;
}

void SummaryAccumulator::judge(RunSummary& s) const {
  char names[256];
  if (s.fault_flags != 0) {
    s.verdict = Verdict::kFaulted;
    s.reason = printf_text("%s latched at t = %.3f s; the coils were then held at zero current and the robot moved "
                           "%.6g m from where it was (error at the end %.6g m)",
                           describe_faults(s.fault_flags, names, sizeof names), s.first_fault_s,
                           s.moved_after_fault_m, s.final_error_m);
  } else if (s.unstable_tuning) {
    s.verdict = Verdict::kUnstableTuning;
    s.reason = "the tuning fails the Routh-Hurwitz check and ran only because it was allowed; no figure of this run "
               "says anything about a stable loop";
  } else if (s.interrupted) {
    s.verdict = Verdict::kInterrupted;
    s.reason = printf_text("SIGINT/SIGTERM ended the run at t = %.3f s after %llu closed-loop cycles; the coils were "
                           "set to zero current",
                           s.run_s, static_cast<unsigned long long>(s.closed_loop_cycles));
  } else if (s.closed_loop_cycles == 0) {
    s.verdict = Verdict::kNeverArmed;
    s.reason = "no closed-loop cycle: " + blockers_text(s.arm_blockers);
  } else if (s.authority_lost) {
    s.verdict = Verdict::kAuthorityLost;
    const char* factor = s.cap_fraction > 0.0 && s.current_limit_fraction > 0.0 ? "the gradient cap and a coil's current limit"
                         : s.current_limit_fraction > 0.0                       ? "a coil's current limit"
                                                                                : "the gradient cap";
    s.reason = printf_text("limited by %s: the gradient sat at a limit in %.1f %% of closed-loop cycles and holding "
                           "the reference against the estimated flow needed more than the cap in %.1f %%; at the cap "
                           "the robot can move at most %.4g m/s relative to the blood, and the flow estimate reached "
                           "%.4g m/s",
                           factor, 100.0 * s.saturated_fraction, 100.0 * s.infeasible_fraction,
                           s.max_relative_speed_mps, s.peak_flow_estimate_mps);
  } else {
    s.verdict = Verdict::kTracked;
    s.reason = printf_text("every one of %llu closed-loop cycles within %.6g m of the reference (RMS %.6g m)",
                           static_cast<unsigned long long>(s.closed_loop_cycles), s.max_error_m, s.rms_error_m);
  }
}

std::string format_summary(const RunSummary& s) {
  char names[256];
  return printf_text("cycles                  %llu (%llu closed loop), %.3f s\n", static_cast<unsigned long long>(s.cycles),
                     static_cast<unsigned long long>(s.closed_loop_cycles), s.run_s) +
         printf_text("RMS tracking error      %.6g m closed loop, %.6g m from the first arming to the end\n",
                     s.rms_error_m, s.run_rms_error_m) +
         printf_text("max tracking error      %.6g m closed loop, %.6g m from the first arming to the end\n",
                     s.max_error_m, s.run_max_error_m) +
         printf_text("final tracking error    %.6g m (the last cycle)\n", s.final_error_m) +
         printf_text("max |u| applied         %.6g T/m\n", s.max_u_tpm) +
         printf_text("cycles at the limit     %.2f %% (cap %.2f %%, current limit %.2f %%)\n",
                     100.0 * s.saturated_fraction, 100.0 * s.cap_fraction, 100.0 * s.current_limit_fraction) +
         printf_text("cycles infeasible       %.2f %%\n", 100.0 * s.infeasible_fraction) +
         printf_text("faults latched          0x%x (%s)\n", s.fault_flags,
                     describe_faults(s.fault_flags, names, sizeof names)) +
         printf_text("verdict                 %s: %s\n", to_string(s.verdict), s.reason.c_str()) +
         printf_text("exit status             %d\n", exit_status(s.verdict));
}

std::string summary_json(const RunSummary& s) {
  char names[256];
  std::string reason;
  for (const char c : s.reason) {
    if (c == '"' || c == '\\') reason += '\\';
    reason += c;
  }
  return printf_text("{\"verdict\": \"%s\", \"exit_status\": %d, \"reason\": \"%s\", ", to_string(s.verdict),
                     exit_status(s.verdict), reason.c_str()) +
         printf_text("\"cycles\": %llu, \"closed_loop_cycles\": %llu, \"run_s\": %.6f, ",
                     static_cast<unsigned long long>(s.cycles), static_cast<unsigned long long>(s.closed_loop_cycles),
                     s.run_s) +
         printf_text("\"rms_error_m\": %.9g, \"max_error_m\": %.9g, \"run_rms_error_m\": %.9g, "
                     "\"run_max_error_m\": %.9g, \"final_error_m\": %.9g, ",
                     s.rms_error_m, s.max_error_m, s.run_rms_error_m, s.run_max_error_m, s.final_error_m) +
         printf_text("\"max_u_tpm\": %.9g, \"saturated_fraction\": %.9g, \"cap_fraction\": %.9g, "
                     "\"current_limit_fraction\": %.9g, \"infeasible_fraction\": %.9g, ",
                     s.max_u_tpm, s.saturated_fraction, s.cap_fraction, s.current_limit_fraction,
                     s.infeasible_fraction) +
         printf_text("\"fault_flags\": %u, \"faults\": \"%s\", \"first_fault_s\": %.6f, \"moved_after_fault_m\": %.9g, ",
                     s.fault_flags, describe_faults(s.fault_flags, names, sizeof names), s.first_fault_s,
                     s.moved_after_fault_m) +
         printf_text("\"interrupted\": %s, \"unstable_tuning\": %s}\n", s.interrupted ? "true" : "false",
                     s.unstable_tuning ? "true" : "false");
}

bool write_summary_json(const std::string& path, const RunSummary& s) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return false;
  const bool written = std::fputs(summary_json(s).c_str(), f) >= 0;
  return std::fclose(f) == 0 && written;
}

}  // namespace ema::firmware
