#include "firmware/run_summary.hpp"

#include "firmware/supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ema::firmware {

void SummaryAccumulator::add(const hal::TelemetryRecord& r, const control::AxisVector& position_m) {
  s_.fault_flags |= r.fault_flags;
  const auto st = static_cast<SupervisorState>(r.state);
  if (st != SupervisorState::kTracking && st != SupervisorState::kHold) return;
  const double e = (r.yd_m - position_m).norm();
  ++s_.cycles;
  sum_sq_ += e * e;
  s_.max_error_m = std::max(s_.max_error_m, e);
  s_.final_error_m = e;
  s_.max_u_tpm = std::max(s_.max_u_tpm, r.u_tpm.norm());
  s_.peak_flow_estimate_mps = std::max(s_.peak_flow_estimate_mps, r.vfhat_mps.norm());
  if (r.saturated) ++saturated_;
  if (!r.authority_ok) ++infeasible_;
}

RunSummary SummaryAccumulator::finish() const {
  RunSummary s = s_;
  if (s.cycles == 0) {
    s.authority_lost = true;
    s.verdict = "no closed-loop cycle: the supervisor never armed (no position, no driver, or no deadman)";
    return s;
  }
  const double n = static_cast<double>(s.cycles);
  s.rms_error_m = std::sqrt(sum_sq_ / n);
  s.saturated_fraction = static_cast<double>(saturated_) / n;
  s.infeasible_fraction = static_cast<double>(infeasible_) / n;
  s.authority_lost = s.saturated_fraction > kLostShare || s.infeasible_fraction > kLostShare;
  if (!s.authority_lost) {
    s.verdict = "feasible";
  } else {
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "authority lost: the gradient sat at its limit in %.1f %% of cycles and holding the reference "
                  "against the estimated flow needed more than the cap in %.1f %% of cycles; at the cap the robot "
                  "can move at most %.4g m/s relative to the blood, and the flow estimate reached %.4g m/s",
                  100.0 * s.saturated_fraction, 100.0 * s.infeasible_fraction, s.max_relative_speed_mps,
                  s.peak_flow_estimate_mps);
    s.verdict = buf;
  }
  return s;
}

std::string format_summary(const RunSummary& s) {
  char names[256];
  char buf[1400];
  std::snprintf(buf, sizeof buf,
                "closed-loop cycles      %llu\n"
                "RMS tracking error      %.6g m\n"
                "max tracking error      %.6g m\n"
                "final tracking error    %.6g m\n"
                "max |u| applied         %.6g T/m\n"
                "cycles at the limit     %.2f %%\n"
                "cycles infeasible       %.2f %%\n"
                "faults latched          0x%x (%s)\n"
                "authority               %s\n",
                static_cast<unsigned long long>(s.cycles), s.rms_error_m, s.max_error_m, s.final_error_m,
                s.max_u_tpm, 100.0 * s.saturated_fraction, 100.0 * s.infeasible_fraction, s.fault_flags,
                describe_faults(s.fault_flags, names, sizeof names),
                s.verdict.c_str());
  return buf;
}

}  // namespace ema::firmware
