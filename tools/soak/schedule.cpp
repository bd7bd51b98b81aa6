#include "tools/soak/schedule.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ema::soak {
namespace {

/// [s] How long the E2E leaky bucket, filled at kE2eRejectionsPerS for window_s, takes to drain to its
/// fault count after the rejections end: until then the fault is present and the reset is refused.
double e2e_drain_s(const firmware::Scenario& cfg, double window_s) {
  const double leak_per_s = cfg.supervisor.e2e_fault_count / cfg.supervisor.e2e_window_s;
  const double level = (kE2eRejectionsPerS - leak_per_s) * window_s + 1.0;  // + the one a cycle may add
  return std::max(0.0, (level - cfg.supervisor.e2e_fault_count) / leak_per_s);
}

sim::JoystickKeyframe frame(double t_s, bool deadman, const std::array<double, 3>& deflection = {}) {
  sim::JoystickKeyframe f;
  f.t_s = t_s;
  f.deadman = deadman;
  f.deflection = deflection;
  return f;
}

}  // namespace

SegmentPlan plan_segment(std::mt19937_64& rng, const firmware::Scenario& cfg, const std::vector<FaultKind>& kinds) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto between = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  std::vector<FaultKind> order = kinds;
  std::shuffle(order.begin(), order.end(), rng);

  SegmentPlan plan;
  plan.injections.reserve(order.size());
  plan.script.reserve(2 + 7 * order.size());
  double armed_s = 0.0;  // the operator holds the deadman from here on
  double drift_m = 0.0;  // [m] how far the flow carried the robot while the coils were off, about
  const int flow_axis = cfg.sim.flow_axis;
  const double upstream = cfg.sim.flow.mean_mps > 0.0 ? -1.0 : 1.0;
  for (const FaultKind k : order) {
    Injection in;
    in.kind = k;
    // First the operator steers the robot back upstream, at full speed, by what the flow carried it
    // while the current was off (at its mean velocity: the robot drifts with the blood).
    const double return_s = std::min(drift_m / cfg.shaper.max_speed_mps, 20.0);
    if (return_s > 0.0) {
      std::array<double, 3> back{};
      back[static_cast<unsigned>(flow_axis)] = upstream;
      plan.script.push_back(frame(armed_s, true, back));
      armed_s += return_s;
    }
    in.from_s = armed_s + between(3.0, 8.0);
    // E2E windows stay short: the bucket they fill must drain before the reset is accepted.
    // A frozen stream lasts past its detection bound (a slow tracker's repeats take longer to count).
    const double window_s = k == FaultKind::kE2eRejections    ? between(0.2, 0.5)
                            : k == FaultKind::kPositionFreeze ? std::max(between(0.3, 2.0), expectation(k, cfg).bound_s + 0.1)
                                                              : between(0.3, 2.0);
    in.until_s = in.from_s + window_s;
    // A thawed frozen stream disagrees with the estimate the loop kept, and the estimator may call itself
    // diverged some frames later: the operator watches a second before resetting.
    const double settle_s = k == FaultKind::kE2eRejections ? e2e_drain_s(cfg, window_s)
                            : k == FaultKind::kPositionFreeze ? 1.0
                                                              : 0.0;
    in.release_s = in.until_s + settle_s + between(0.05, 0.5);
    in.reset_s = in.release_s + 0.2;
    in.rearm_s = in.reset_s + kResetHoldS + 0.3;
    // Tracking until the injection: there and back with one random deflection, so that the reference
    // comes back to about where it started.
    std::array<double, 3> d{};
    for (int a = 0; a < cfg.axes; ++a) d[static_cast<unsigned>(a)] = between(-1.0, 1.0);
    const double mid_s = 0.5 * (armed_s + in.from_s);
    plan.script.push_back(frame(armed_s, true, d));
    plan.script.push_back(frame(mid_s, true, {-d[0], -d[1], -d[2]}));
    // Until a frozen stream is detected the loop steers by a position that does not move: the operator
    // holds the stick still, for chasing a moving reference so would drive the robot away.
    if (k == FaultKind::kPositionFreeze) plan.script.push_back(frame(in.from_s, true));
    plan.script.push_back(frame(in.release_s, false));
    sim::JoystickKeyframe reset = frame(in.reset_s, false);
    reset.reset = true;
    plan.script.push_back(reset);
    plan.script.push_back(frame(in.reset_s + kResetHoldS, false));
    plan.injections.push_back(in);
    armed_s = in.rearm_s;
    // A hold keeps the robot where it is; a latched fault does not.
    drift_m = k == FaultKind::kJoystickDisconnect ? 0.0 : std::abs(cfg.sim.flow.mean_mps) * (in.rearm_s - in.from_s);
  }
  plan.script.push_back(frame(armed_s, true));
  plan.duration_s = armed_s + between(3.0, 6.0);
  return plan;
}

firmware::Scenario scheduled(const firmware::Scenario& cfg, const SegmentPlan& plan) {
  firmware::Scenario out = cfg;
  constexpr double kNever = std::numeric_limits<double>::infinity();
  for (const FaultKind k : kAllFaultKinds) inject(k, kNever, kNever, out);  // none but the plan's
  out.sim.faults.e2e_rejections_per_s = 0.0;
  out.sim.joystick = plan.script;
  out.sim.duration_s = plan.duration_s;
  for (const Injection& in : plan.injections) inject(in.kind, in.from_s, in.until_s, out);
  return out;
}

}  // namespace ema::soak
