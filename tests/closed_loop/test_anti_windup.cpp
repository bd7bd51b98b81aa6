// Anti-windup: a flow the actuator cannot hold against for 3 s, then one it can. Once the cap releases,
// the overshoot with anti-windup must be much smaller than without.
#include "closed_loop/sim_fixture.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace ema::testing {
namespace {

/// Largest overshoot past the reference, upstream (e > 0 once the robot has been carried downstream,
/// e = y_d - y < 0), after the first cycle at which the cap releases following the strong flow.
double overshoot_after_release(bool anti_windup) {
  firmware::Scenario cfg = shipped("feasible_eq29_1d.toml");
  cfg.estimator = firmware::EstimatorKind::kTruth;
  cfg.flow_knowledge = firmware::FlowKnowledge::kZero;  // the integral must carry the flow
  cfg.anti_windup = anti_windup;
  // 12 mm/s of steady flow exceeds the 10.1 mm/s the cap can hold against (test_plant.cpp); after 3 s it
  // halves to 6 mm/s, which the cap can hold (about 6e-3 T/m).
  cfg.sim.flow.kind = control::FlowKind::kPulsatileHalved;
  cfg.sim.flow.pulse_amplitude = 0.0;
  cfg.sim.flow.mean_mps = 0.012;
  cfg.sim.flow.halve_after_s = 3.0;
  cfg.sim.joystick = {{0.0, {0, 0, 0}, true, false}};  // hold still
  cfg.sim.duration_s = 15.0;
  const SimRun r = run(cfg);
  bool released = false;
  double overshoot = 0.0;
  for (const auto& s : r.samples) {
    if (s.record.t_ns < 3'000'000'000LL) continue;
    if (!s.record.saturated) released = true;
    if (released) overshoot = std::max(overshoot, s.record.yd_m[0] - s.truth->position_m[0]);
  }
  return overshoot;
}

TEST(AntiWindup, OvershootAfterSaturationIsMuchSmallerWithAntiWindup) {
  const double with = overshoot_after_release(true);
  const double without = overshoot_after_release(false);
  RecordProperty("overshoot_with_anti_windup_m", std::to_string(with));
  RecordProperty("overshoot_without_anti_windup_m", std::to_string(without));
  std::printf("overshoot after release: %.3g m with anti-windup, %.3g m without\n", with, without);
  EXPECT_GT(without, 1e-3);  // the wound-up integral throws the robot millimetres past the reference
  EXPECT_LT(with, 0.2 * without);
}

}  // namespace
}  // namespace ema::testing
