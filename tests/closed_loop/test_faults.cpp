// Every fault source injected through the simulated HAL: detected within its detection time, zero current
// commanded in the same cycle (within the 2-cycle budget), latched. Loop overruns need real time: they are
// in test_overrun.cpp.
#include "closed_loop/sim_fixture.hpp"

#include "firmware/supervisor.hpp"
#include "firmware/wiring.hpp"
#include "sim_hal/sim_coil_drivers.hpp"
#include "sim_hal/sim_plant.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ema::testing {
namespace {

using firmware::SupervisorState;

constexpr std::int64_t kInjectNs = 5'000'000'000;  // every fault is injected at t = 5 s

firmware::Scenario base() {
  firmware::Scenario cfg = shipped("feasible_eq29_1d.toml");
  cfg.sim.duration_s = 6.0;
  return cfg;
}

/// The first cycle at which `bit` is latched, or nullptr.
const firmware::LogRow* first_with(const SimRun& r, std::uint32_t bit) {
  for (const auto& s : r.samples)
    if (s.record.fault_flags & bit) return &s;
  return nullptr;
}

/// [ns] The first cycle that reads the tracker frame imaged `frames` frame periods after the first frame at
/// or after the injection (frames every 1 / rate_hz from t = 0; each arrives one latency after it is
/// imaged and is read by the first cycle at or after its arrival).
std::int64_t cycle_reading_frame(const firmware::Scenario& cfg, int frames) {
  const std::int64_t period_ns = firmware::loop_period_ns(cfg);
  const std::int64_t frame_ns = std::llround(1e9 / cfg.sim.sensor.rate_hz);
  const std::int64_t first_frame_ns = (kInjectNs + frame_ns - 1) / frame_ns * frame_ns;
  const std::int64_t arrival_ns = first_frame_ns + frames * frame_ns + std::llround(cfg.sim.sensor.latency_s * 1e9);
  return (arrival_ns + period_ns - 1) / period_ns * period_ns;
}

/// From the first faulted cycle on, every cycle commands zero current in the fault state.
void expect_safe_from(const SimRun& r, const firmware::LogRow* first) {
  bool after = false;
  for (const auto& s : r.samples) {
    if (&s == first) after = true;
    if (!after) continue;
    ASSERT_EQ(static_cast<SupervisorState>(s.record.state), SupervisorState::kFault) << s.record.t_ns;
    ASSERT_EQ(s.record.current_a.cwiseAbs().maxCoeff(), 0.0) << s.record.t_ns;
    ASSERT_EQ(s.record.u_tpm.norm(), 0.0) << s.record.t_ns;
  }
}

/// `bit` latches first at detect_ns, alone, with no fault in any cycle before, and the safe state holds
/// from there on.
void expect_latched_alone_at(const SimRun& r, std::uint32_t bit, std::int64_t detect_ns) {
  const auto* f = first_with(r, bit);
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->record.t_ns, detect_ns);
  EXPECT_EQ(f->record.fault_flags, bit);
  for (const auto& s : r.samples) {
    if (s.record.t_ns >= detect_ns) break;
    ASSERT_EQ(s.record.fault_flags, 0u) << s.record.t_ns;
  }
  expect_safe_from(r, f);
}

TEST(Faults, TrackingRunsUntilTheInjectionWithoutAnyFault) {
  // The baseline: without injection the run arms and never faults, or the tests below prove nothing.
  const SimRun r = run(base());
  EXPECT_EQ(r.summary.fault_flags, 0u);
  EXPECT_GT(r.summary.cycles, 5000u);
}

TEST(Faults, DriverHeartbeatLossLatchesAndZeroesCurrentInTheSameCycle) {
  firmware::Scenario cfg = base();
  cfg.sim.faults.heartbeat_stop_after_s = 5.0;
  const SimRun r = run(cfg);
  const auto* f = first_with(r, firmware::kFaultDriverHeartbeat);
  ASSERT_NE(f, nullptr);
  // The in-process drivers report the loss at once; the first cycle at or after 5 s sees it.
  EXPECT_EQ(f->record.t_ns, kInjectNs);
  expect_safe_from(r, f);
}

TEST(Faults, DriverEmergencyLatches) {
  firmware::Scenario cfg = base();
  cfg.sim.faults.emergency_after_s = 5.0;
  const SimRun r = run(cfg);
  const auto* f = first_with(r, firmware::kFaultDriverEmergency);
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->record.t_ns, kInjectNs);
  expect_safe_from(r, f);
}

TEST(Faults, DriverThatLeavesOperationalWithoutAnEmergencyLatches) {
  firmware::Scenario cfg = base();
  cfg.sim.faults.not_operational_after_s = 5.0;
  const SimRun r = run(cfg);
  const auto* f = first_with(r, firmware::kFaultDriverNotOperational);
  ASSERT_NE(f, nullptr);
  // The in-process node reports its state at once; the first cycle at or after 5 s sees it, and it is
  // this bit alone: the node is alive (no heartbeat fault) and sent no emergency.
  EXPECT_EQ(f->record.t_ns, kInjectNs);
  EXPECT_EQ(f->record.fault_flags, firmware::kFaultDriverNotOperational);
  expect_safe_from(r, f);
}

TEST(Faults, BusOffLatches) {
  firmware::Scenario cfg = base();
  cfg.sim.faults.bus_off_after_s = 5.0;
  const SimRun r = run(cfg);
  const auto* f = first_with(r, firmware::kFaultBus);
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->record.t_ns, kInjectNs);
  expect_safe_from(r, f);
}

TEST(Faults, TrackerThatStopsIsDetectedWithinThePositionTimeout) {
  firmware::Scenario cfg = base();
  cfg.sim.sensor.stop_after_s = 5.0;
  const SimRun r = run(cfg);
  const firmware::LogRow* f = nullptr;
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
  firmware::Scenario cfg = base();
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

TEST(Faults, NonFiniteControlOutputZeroesCurrentAtOnceAndLatchesNextCycle) {
  // The estimator blows up numerically at 5 s (NaN velocity) and still reports itself healthy, so only
  // the law's guard can catch it: the NaN request is refused in the cycle that computes it and the fault
  // latches in the supervisor's next step, one loop period later.
  firmware::Scenario cfg = base();
  cfg.sim.estimate_non_finite_after_s = 5.0;
  const SimRun r = run(cfg);
  const std::int64_t period_ns = firmware::loop_period_ns(cfg);
  for (const auto& s : r.samples) ASSERT_TRUE(s.record.current_a.allFinite()) << s.record.t_ns;
  const firmware::LogRow* at = nullptr;
  for (const auto& s : r.samples)
    if (s.record.t_ns >= kInjectNs) { at = &s; break; }
  ASSERT_NE(at, nullptr);
  ASSERT_EQ(at->record.t_ns, kInjectNs);
  ASSERT_EQ(static_cast<SupervisorState>((at - 1)->record.state), SupervisorState::kTracking);  // was driving
  EXPECT_EQ(at->record.current_a.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(at->record.u_tpm.norm(), 0.0);
  const auto* f = first_with(r, firmware::kFaultNonFiniteOutput);
  ASSERT_NE(f, nullptr);
  EXPECT_GE(f->record.t_ns, kInjectNs);
  EXPECT_LE(f->record.t_ns, kInjectNs + period_ns);
  EXPECT_EQ(r.summary.fault_flags & firmware::kFaultEstimator, 0u);  // the estimator never admitted it
  expect_safe_from(r, f);
}

TEST(Faults, NonFinitePositionLatchesWhenTheFirstNaNFrameArrives) {
  firmware::Scenario cfg = base();
  cfg.sim.sensor.non_finite_after_s = 5.0;
  const SimRun r = run(cfg);
  // The first frame imaged at or after 5 s (frames every 1 / rate_hz from t = 0: 10 ms at 100 Hz, so the
  // one at 5.000 s) arrives one latency later (10 ms) and is polled by the first cycle at or after its
  // arrival (1 ms grid): 5.010 s. The finite frame before it (4.990 s) arrives at 5.000 s.
  const std::int64_t detect_ns = cycle_reading_frame(cfg, 0);
  // Detected from the measurement itself, before the estimator starves or the stream goes stale, and as
  // what it is: a NaN coordinate is not also "outside the workspace".
  expect_latched_alone_at(r, firmware::kFaultPositionNonFinite, detect_ns);
}

TEST(Faults, FrozenStreamLatchesAtTheConfiguredRepeatCount) {
  firmware::Scenario cfg = base();
  cfg.sim.sensor.freeze_after_s = 5.0;
  const SimRun r = run(cfg);
  // The first frame imaged at or after 5 s (the one at 5.000 s) is the frozen one, each later frame
  // repeats it exactly; the position_frozen_frames-th repeat is imaged that many frame periods later,
  // arrives one latency after, and is read by the first cycle at or after its arrival (1 ms grid).
  const int n = cfg.supervisor.position_frozen_frames;
  ASSERT_GT(n, 0) << "the shipped configuration detects a frozen stream";
  const std::int64_t detect_ns = cycle_reading_frame(cfg, n);
  // Nothing else first: until then the frames are finite, inside the box and on time.
  expect_latched_alone_at(r, firmware::kFaultPositionFrozen, detect_ns);
}

TEST(Faults, EndToEndRejectionsBelowTheLeakRateNeverFault) {
  // The bucket drains e2e_fault_count per e2e_window_s (10 per 1 s). A steady 9 rejections/s from t = 0
  // comes 1/9 s apart, longer than the 0.1 s one rejection takes to drain: the bucket never holds more
  // than 1, far from more than 10.
  firmware::Scenario cfg = base();
  const double leak_per_s = cfg.supervisor.e2e_fault_count / cfg.supervisor.e2e_window_s;
  cfg.sim.faults.e2e_rejections_per_s = 0.9 * leak_per_s;
  const SimRun r = run(cfg);
  EXPECT_EQ(r.summary.fault_flags, 0u);
  // Not vacuous: the drivers did report the stream, floor(9/s x 6 s) = 54 rejections by the end.
  sim::SimPlantConfig pc;
  pc.actuation = cfg.actuation;
  sim::SimPlant plant(pc);
  sim::SimCoilDrivers drivers(plant, static_cast<int>(cfg.actuation.cols()), cfg.sim.faults);
  const auto end_ns = static_cast<std::int64_t>(std::llround(cfg.sim.duration_s * 1e9));
  EXPECT_EQ(drivers.poll(end_ns).e2e_rejected,
            static_cast<std::uint64_t>(std::floor(cfg.sim.faults.e2e_rejections_per_s * cfg.sim.duration_s)));
}

TEST(Faults, EndToEndBurstFaultsAtTheCycleTheBucketOverflows) {
  // One rejection per cycle from 5 s on. Per cycle the bucket leaks L = count x period / window
  // = 10 x 1 ms / 1 s = 0.01 and takes f = 1: empty before, it holds b_n = f + (n - 1)(f - L) at the n-th
  // cycle after 5 s (n >= 1), which first exceeds count = 10 at n = floor((count - f) / (f - L)) + 2
  // = floor(9 / 0.99) + 2 = 11 (b_10 = 9.91, b_11 = 10.9): the fault is at 5.011 s.
  firmware::Scenario cfg = base();
  cfg.sim.faults.e2e_rejections_per_s = cfg.rate_hz;
  cfg.sim.faults.e2e_rejections_after_s = 5.0;
  const SimRun r = run(cfg);
  const std::int64_t period_ns = firmware::loop_period_ns(cfg);
  const double count = cfg.supervisor.e2e_fault_count;
  const double f_per_cycle = cfg.sim.faults.e2e_rejections_per_s / cfg.rate_hz;
  const double leak_per_cycle = count * cfg.period_s() / cfg.supervisor.e2e_window_s;
  const auto n = static_cast<std::int64_t>(std::floor((count - f_per_cycle) / (f_per_cycle - leak_per_cycle))) + 2;
  const auto* f = first_with(r, firmware::kFaultE2e);
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->record.t_ns, kInjectNs + n * period_ns);
  EXPECT_EQ(f->record.fault_flags, firmware::kFaultE2e);
  expect_safe_from(r, f);
}

TEST(Faults, LostJoystickHoldsWithoutFault) {
  firmware::Scenario cfg = base();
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
  firmware::Scenario cfg = shipped("feasible_eq29_1d.toml");
  const SimRun r = run(cfg);
  const auto& last = r.samples.back();
  EXPECT_EQ(static_cast<SupervisorState>(last.record.state), SupervisorState::kHold);
  EXPECT_LT(std::abs(last.record.yd_dot_mps[0]), 1e-9);
  EXPECT_LT(std::abs(last.record.yd_m[0] - last.truth->position_m[0]), 100e-6);
}

}  // namespace
}  // namespace ema::testing
