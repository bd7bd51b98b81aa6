// The soak's seeded random schedule: one segment of simulated time on one scenario, with every fault kind
// injected once in a random order while the robot is tracking, each over a random window, and after it
// has cleared the operator's reset (deadman released, reset pressed and released, deadman pressed again)
// in the scripted joystick. docs/soak.md, "The schedule".
#pragma once

#include "firmware/sim/scenario.hpp"
#include "sim_hal/scripted_joystick.hpp"
#include "tools/soak/fault_kinds.hpp"

#include <random>
#include <vector>

namespace ema::soak {

/// One injection and the operator's answer to it; every time in [s] of the segment's virtual time.
struct Injection {
  FaultKind kind = FaultKind::kHeartbeatStop;
  double from_s = 0.0;     ///< the fault starts
  double until_s = 0.0;    ///< it clears
  double release_s = 0.0;  ///< the operator releases the deadman (once the fault has cleared)
  double reset_s = 0.0;    ///< presses reset (released kResetHoldS later)
  double rearm_s = 0.0;    ///< presses the deadman again
};

/// [s] How long the operator holds the reset button.
inline constexpr double kResetHoldS = 0.1;

struct SegmentPlan {
  double duration_s = 0.0;              ///< [s] virtual time the segment runs
  std::vector<Injection> injections;    ///< in time order, every kind once
  std::vector<sim::JoystickKeyframe> script;  ///< the operator, at most ScriptedJoystick::kMaxKeyframes lines
};

/// Draws one segment for cfg (its axes, its flow, its supervisor's E2E bucket) from rng, injecting each
/// of kinds once (in the soak: every kind, kAllFaultKinds).
SegmentPlan plan_segment(std::mt19937_64& rng, const firmware::Scenario& cfg, const std::vector<FaultKind>& kinds);

/// cfg with plan's operator script and fault windows in place of its own [sim.joystick] and faults.
firmware::Scenario scheduled(const firmware::Scenario& cfg, const SegmentPlan& plan);

}  // namespace ema::soak
