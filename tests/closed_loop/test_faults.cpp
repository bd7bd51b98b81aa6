// Every fault source injected through the simulated HAL: detected within its detection time, zero current
// commanded in the same cycle (within the 2-cycle budget), latched.
#include "closed_loop/sim_fixture.hpp"

#include "firmware/supervisor.hpp"

#include <gtest/gtest.h>

namespace ema::testing {
namespace {

using firmware::SupervisorState;

constexpr std::int64_t kInjectNs = 5'000'000'000;  // every fault is injected at t = 5 s

firmware::ControllerConfig base() {
  firmware::ControllerConfig cfg = shipped("feasible_eq29_1d.toml");
  cfg.sim.duration_s = 6.0;
  return cfg;
}

/// The first cycle at which `bit` is latched, or nullptr.
const firmware::SimSample* first_with(const SimRun& r, std::uint32_t bit) {
  for (const auto& s : r.samples)
    if (s.record.fault_flags & bit) return &s;
  return nullptr;
}

/// From the first faulted cycle on, every cycle commands zero current in the fault state.
void expect_safe_from(const SimRun& r, const firmware::SimSample* first) {
  bool after = false;
  for (const auto& s : r.samples) {
    if (&s == first) after = true;
    if (!after) continue;
    ASSERT_EQ(static_cast<SupervisorState>(s.record.state), SupervisorState::kFault) << s.record.t_ns;
    ASSERT_EQ(s.record.current_a.cwiseAbs().maxCoeff(), 0.0) << s.record.t_ns;
    ASSERT_EQ(s.record.u_tpm.norm(), 0.0) << s.record.t_ns;
  }
}

TEST(Faults, TrackingRunsUntilTheInjectionWithoutAnyFault) {
  // The baseline: without injection the run arms and never faults, or the tests below prove nothing.
  const SimRun r = run(base());
  EXPECT_EQ(r.summary.fault_flags, 0u);
  EXPECT_GT(r.summary.cycles, 5000u);
}

TEST(Faults, DriverHeartbeatLossLatchesAndZeroesCurrentInTheSameCycle) {
  firmware::ControllerConfig cfg = base();
  cfg.sim.faults.heartbeat_stop_after_s = 5.0;
  const SimRun r = run(cfg);
  const auto* f = first_with(r, firmware::kFaultDriverHeartbeat);
  ASSERT_NE(f, nullptr);
  // The in-process drivers report the loss at once; the first cycle at or after 5 s sees it.
  EXPECT_EQ(f->record.t_ns, kInjectNs);
  expect_safe_from(r, f);
}

TEST(Faults, DriverEmergencyLatches) {
  firmware::ControllerConfig cfg = base();
  cfg.sim.faults.emergency_after_s = 5.0;
  const SimRun r = run(cfg);
  const auto* f = first_with(r, firmware::kFaultDriverEmergency);
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->record.t_ns, kInjectNs);
  expect_safe_from(r, f);
}

TEST(Faults, BusOffLatches) {
  firmware::ControllerConfig cfg = base();
  cfg.sim.faults.bus_off_after_s = 5.0;
  const SimRun r = run(cfg);
  const auto* f = first_with(r, firmware::kFaultBus);
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->record.t_ns, kInjectNs);
  expect_safe_from(r, f);
}

TEST(Faults, TrackerThatStopsIsDetectedWithinThePositionTimeout) {
  firmware::ControllerConfig cfg = base();
  cfg.sim.sensor.stop_after_s = 5.0;
  const SimRun r = run(cfg);
  const firmware::SimSample* f = nullptr;
  for (const auto& s : r.samples)
    if (s.record.fault_flags) { f = &s; break; }
  ASSERT_NE(f, nullptr);
  EXPECT_TRUE(f->record.fault_flags & (firmware::kFaultPositionStale | firmware::kFaultEstimator));
  // The last frame is imaged just before 5 s and arrives one latency later; the stale limit runs from
  // there (position_timeout_s = max(3 periods, 50 ms) = 50 ms at 100 Hz); one loop period of rounding.
  const double bound_s = 5.0 + cfg.sim.sensor.latency_s + cfg.supervisor.position_timeout_s + 1e-3;
  EXPECT_LE(control::to_seconds(f->record.t_ns), bound_s + 1e-9);
  EXPECT_GT(f->record.t_ns, kInjectNs);
  expect_safe_from(r, f);
}

TEST(Faults, PositionOutsideTheWorkspaceLatches) {
  firmware::ControllerConfig cfg = base();
  // The script drives the robot 1 s x 2 mm/s = 2 mm upstream from 1 s on: a 1 mm box is left at ~1.5 s.
  cfg.supervisor.workspace_min_m[0] = -1e-3;
  cfg.supervisor.workspace_max_m[0] = 1e-3;
  const SimRun r = run(cfg);
  const auto* f = first_with(r, firmware::kFaultPositionOutside);
  ASSERT_NE(f, nullptr);
  EXPECT_GT(f->record.t_ns, 1'000'000'000);
  EXPECT_LT(f->record.t_ns, 3'000'000'000);
  expect_safe_from(r, f);
}

TEST(Faults, LostJoystickHoldsWithoutFault) {
  firmware::ControllerConfig cfg = base();
  cfg.sim.joystick_disconnect_after_s = 5.0;
  const SimRun r = run(cfg);
  EXPECT_EQ(r.summary.fault_flags, 0u);
  for (const auto& s : r.samples) {
    const auto st = static_cast<SupervisorState>(s.record.state);
    // Within the 100 ms joystick timeout (plus a cycle) the loop is in hold, and stays there, energized.
    if (s.record.t_ns >= kInjectNs + 101'000'000) {
      ASSERT_EQ(st, SupervisorState::kHold) << s.record.t_ns;
    }
    if (s.record.t_ns > 1'000'000'000 && s.record.t_ns < kInjectNs) {
      ASSERT_EQ(st, SupervisorState::kTracking) << s.record.t_ns;
    }
  }
}

TEST(Faults, HoldBringsTheReferenceToAStop) {
  // The shipped script releases the deadman at 17 s: by 20 s the reference is at rest and the robot held.
  firmware::ControllerConfig cfg = shipped("feasible_eq29_1d.toml");
  const SimRun r = run(cfg);
  const auto& last = r.samples.back();
  EXPECT_EQ(static_cast<SupervisorState>(last.record.state), SupervisorState::kHold);
  EXPECT_LT(std::abs(last.record.yd_dot_mps[0]), 1e-9);
  EXPECT_LT(std::abs(last.record.yd_m[0] - last.y_true_m[0]), 100e-6);
}

}  // namespace
}  // namespace ema::testing
