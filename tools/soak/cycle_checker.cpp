#include "tools/soak/cycle_checker.hpp"

#include "firmware/supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ema::soak {
namespace {

using firmware::SupervisorState;

/// Relative slack on a limit: the allocation's A A+ g reproduces g to rounding, not exactly.
constexpr double kSlack = 1e-9;

/// v with nine significant digits.
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

/// [s] -> "x.xxx ms"
std::string ms(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f ms", 1e3 * s);
  return buf;
}

std::string bits_text(std::uint32_t bits) {
  char buf[256];
  return firmware::describe_faults(bits, buf, sizeof buf);
}

bool closed_loop(std::uint8_t s) {
  return s == static_cast<std::uint8_t>(SupervisorState::kTracking) || s == static_cast<std::uint8_t>(SupervisorState::kHold);
}

/// The index of the first non-finite entry of v's first n, or -1.
int first_non_finite(const auto& v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return i;
  return -1;
}

std::size_t index_of(FaultKind k) { return static_cast<std::size_t>(k); }

}  // namespace

CycleChecker::CycleChecker(const firmware::Scenario& cfg, const SegmentPlan& plan)
    : cfg_(cfg), plan_(plan), cap_tpm_(std::min(kRequiredCapTpm, cfg.gradient_cap_tpm)), period_s_(cfg.period_s()) {
  open_.reserve(plan.injections.size());
  vhat_exempt_.reserve(plan.injections.size());
  uraw_exempt_.reserve(plan.injections.size());
}

Violation CycleChecker::at(const char* invariant, double t_s, std::string what) const {
  return Violation{invariant, cycle_, t_s, std::move(what)};
}

void CycleChecker::extend(CycleRanges& r, std::int64_t cycle) {
  if (!r.empty() && r.back().second + 1 == cycle) r.back().second = cycle;
  else r.emplace_back(cycle, cycle);
}

std::optional<Violation> CycleChecker::check(const firmware::LogRow& row, const control::CoilVector& delivered_a) {
  const hal::TelemetryRecord& r = row.record;
  const double t_s = control::to_seconds(r.t_ns);
  // The segment's cycles follow one another one period apart from t = 0.
  if (std::abs(t_s - static_cast<double>(cycle_) * period_s_) > 1e-9)
    return at("csv", t_s, "cycle time " + num(t_s) + " s, expected " + num(static_cast<double>(cycle_) * period_s_) +
                               " s (one period after the previous)");
  while (next_ < plan_.injections.size() && plan_.injections[next_].from_s <= t_s) {
    const Injection& in = plan_.injections[next_++];
    if (prev_state_ != static_cast<std::uint8_t>(SupervisorState::kTracking))
      return at("re-arm", t_s, std::string("not tracking when ") + to_string(in.kind) + " is injected (state " +
                                   firmware::to_string(static_cast<SupervisorState>(prev_state_)) +
                                   "): the previous reset did not bring the run back");
    Open o{in, expectation(in.kind, cfg_), false};
    KindStats& s = stats_[index_of(in.kind)];
    ++s.injections;
    s.bound_s = std::max(s.bound_s, o.expect.bound_s);
    open_.push_back(o);
  }
  if (auto v = check_values(row, delivered_a, t_s)) return v;
  if (auto v = check_reaction(row, delivered_a, t_s)) return v;

  const std::uint32_t fresh = r.fault_flags & ~prev_latched_;
  if (fresh && open_.empty())
    return at("unscheduled-fault", t_s, "latched " + bits_text(fresh) + " with no fault injected");
  for (const Open& o : open_) stats_[index_of(o.in.kind)].latched_bits |= r.fault_flags;
  const auto state = static_cast<SupervisorState>(r.state);
  const auto prev = static_cast<SupervisorState>(prev_state_);
  if (prev == SupervisorState::kFault && state == SupervisorState::kWaitingForDrivers) ++resets_;
  if (state == SupervisorState::kTracking && prev != SupervisorState::kTracking) {
    if (ever_tracked_) ++rearms_;
    ever_tracked_ = true;
  }
  // An injection is over once the operator's reset has been pressed and released.
  std::erase_if(open_, [t_s](const Open& o) { return t_s >= o.in.reset_s + kResetHoldS; });
  prev_state_ = r.state;
  prev_latched_ = r.fault_flags;
  ++cycle_;
  return std::nullopt;
}

std::optional<Violation> CycleChecker::check_values(const firmware::LogRow& row, const control::CoilVector& delivered_a,
                                                    double t_s) {
  const hal::TelemetryRecord& r = row.record;
  const int axes = cfg_.axes;
  const int coils = static_cast<int>(cfg_.actuation.cols());
  // The estimate's velocity is NaN while that fault is injected, and the law's request computed from it
  // stays in the record until the law runs again: the injected value itself, logged as it was.
  const bool nan_injected = std::any_of(open_.begin(), open_.end(), [t_s](const Open& o) {
    return o.in.kind == FaultKind::kEstimateNonFinite && t_s < o.in.until_s;
  });
  if (closed_loop(r.state)) uraw_stale_nan_ = nan_injected;
  if (nan_injected) extend(vhat_exempt_, cycle_);
  if (uraw_stale_nan_) extend(uraw_exempt_, cycle_);
  const auto non_finite = [&](const char* name, const auto& v, int n) -> std::optional<Violation> {
    const int i = first_non_finite(v, n);
    if (i < 0) return std::nullopt;
    return at("non-finite", t_s, std::string(name) + "[" + std::to_string(i) + "] = " + num(v[i]));
  };
  std::optional<Violation> v;
  if (!v) v = non_finite("y_m", r.y_m, axes);
  if (!v) v = non_finite("yd_m", r.yd_m, axes);
  if (!v) v = non_finite("e_m", r.e_m, axes);
  if (!v && !nan_injected) v = non_finite("vhat_mps", r.vhat_mps, axes);
  if (!v) v = non_finite("vfhat_mps", r.vfhat_mps, axes);
  if (!v) v = non_finite("u_tpm", r.u_tpm, axes);
  if (!v && !uraw_stale_nan_) v = non_finite("uraw_tpm", r.uraw_tpm, axes);
  if (!v) v = non_finite("current_a", r.current_a, coils);
  if (!v) v = non_finite("delivered current_a", delivered_a, coils);
  if (!v && row.truth) v = non_finite("true position_m", row.truth->position_m, axes);
  if (!v && row.truth) v = non_finite("true velocity_mps", row.truth->velocity_mps, axes);
  if (!v && row.truth) v = non_finite("true flow_mps", row.truth->flow_mps, axes);
  if (v) return v;

  const double u_tpm = r.u_tpm.head(axes).norm();
  if (u_tpm > cap_tpm_ * (1.0 + kSlack))
    return at("cap", t_s, "|u| = " + num(u_tpm) + " T/m logged, above the cap " + num(cap_tpm_) + " T/m");
  // The gradient the delivered currents make through the calibrated actuation matrix, computed here.
  double g2 = 0.0;
  for (int a = 0; a < axes; ++a) {
    double ga = 0.0;
    for (int j = 0; j < coils; ++j) ga += cfg_.actuation(a, j) * delivered_a[j];
    g2 += ga * ga;
  }
  if (std::sqrt(g2) > cap_tpm_ * (1.0 + kSlack))
    return at("cap", t_s, "|A i| = " + num(std::sqrt(g2)) + " T/m from the delivered currents, above the cap " + num(cap_tpm_) + " T/m");
  for (int j = 0; j < coils; ++j) {
    const double limit_a = cfg_.current_limit_a[j];
    if (std::abs(delivered_a[j]) > limit_a * (1.0 + kSlack))
      return at("coil-limit", t_s, "coil " + std::to_string(j) + ": " + num(delivered_a[j]) + " A delivered, limit " + num(limit_a) + " A");
  }
  return std::nullopt;
}

std::optional<Violation> CycleChecker::check_reaction(const firmware::LogRow& row, const control::CoilVector& delivered_a,
                                                      double t_s) {
  const hal::TelemetryRecord& r = row.record;
  const int coils = static_cast<int>(cfg_.actuation.cols());
  const double peak_a = delivered_a.head(coils).cwiseAbs().maxCoeff();
  const auto state = static_cast<SupervisorState>(r.state);
  // Zero current from the cycle after a fault latched (the latching cycle itself may still carry the
  // last setpoints: the 2-cycle budget), and whenever the loop is disarmed.
  const bool after_latch = prev_state_ == static_cast<std::uint8_t>(SupervisorState::kFault);
  const bool disarmed = !closed_loop(r.state) && state != SupervisorState::kFault;
  if ((after_latch || disarmed) && peak_a != 0.0)
    return at("zero-current", t_s, num(peak_a) + " A delivered to a coil in state " + firmware::to_string(state) +
                                       (after_latch ? " after the fault latched" : ""));
  for (Open& o : open_) {
    KindStats& s = stats_[index_of(o.in.kind)];
    const double dt_s = t_s - o.in.from_s;
    const char* kind = to_string(o.in.kind);
    if (o.expect.reaction == Reaction::kLatch) {
      if (!o.detected && r.fault_flags != 0 && !(r.fault_flags & o.expect.bits))
        return at("detection", t_s, std::string(kind) + ": latched " + bits_text(r.fault_flags) + " instead of " +
                                        bits_text(o.expect.bits));
      // Past the bound the fault must have latched and the current be zero, until the operator's reset.
      if (dt_s > o.expect.bound_s + period_s_ && t_s < o.in.reset_s && peak_a != 0.0)
        return at("zero-current", t_s, std::string(kind) + ": " + num(peak_a) + " A delivered " + ms(dt_s) + " after the injection");
    }
    if (o.detected) continue;
    const bool reacted = o.expect.reaction == Reaction::kLatch ? (r.fault_flags & o.expect.bits) != 0
                                                                : state != SupervisorState::kTracking;
    if (!reacted) {
      if (dt_s > o.expect.bound_s + kSlack)
        return at("detection", t_s, std::string(kind) + ": no reaction " + ms(dt_s) + " after the injection, bound " + ms(o.expect.bound_s) +
                                        (o.expect.reaction == Reaction::kLatch ? " (" + bits_text(o.expect.bits) + ")" : " (hold)"));
      continue;
    }
    o.detected = true;
    s.min_detect_s = s.detections == 0 ? dt_s : std::min(s.min_detect_s, dt_s);
    s.max_detect_s = s.detections == 0 ? dt_s : std::max(s.max_detect_s, dt_s);
    ++s.detections;
  }
  return std::nullopt;
}

std::optional<Violation> CycleChecker::finish() const {
  const double t_s = static_cast<double>(cycle_ - 1) * period_s_;
  if (next_ != plan_.injections.size())
    return Violation{"re-arm", cycle_ - 1, t_s, "the segment ended before all its injections"};
  if (prev_state_ != static_cast<std::uint8_t>(SupervisorState::kTracking))
    return Violation{"re-arm", cycle_ - 1, t_s,
                     std::string("not tracking at the end of the segment after the last reset (state ") +
                         firmware::to_string(static_cast<SupervisorState>(prev_state_)) + ")"};
  return std::nullopt;
}

void accumulate(std::array<KindStats, kAllFaultKinds.size()>& run, const std::array<KindStats, kAllFaultKinds.size()>& seg) {
  for (std::size_t i = 0; i < run.size(); ++i) {
    KindStats& a = run[i];
    const KindStats& b = seg[i];
    if (b.detections) {
      a.min_detect_s = a.detections == 0 ? b.min_detect_s : std::min(a.min_detect_s, b.min_detect_s);
      a.max_detect_s = a.detections == 0 ? b.max_detect_s : std::max(a.max_detect_s, b.max_detect_s);
    }
    a.injections += b.injections;
    a.detections += b.detections;
    a.bound_s = std::max(a.bound_s, b.bound_s);
    a.latched_bits |= b.latched_bits;
  }
}

}  // namespace ema::soak
