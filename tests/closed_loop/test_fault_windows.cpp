// The simulated HAL's faults as windows (sim_hal/fault_window.hpp): each clears at the end of its window,
// the drivers' latched faults stay in the node until the controller's reset, and a run that is reset
// after the fault cleared tracks again. A window without an end is the "from then on" of the *_after_s
// keys, which test_faults.cpp covers.
#include "closed_loop/sim_fixture.hpp"

#include "firmware/supervisor.hpp"
#include "firmware/wiring.hpp"
#include "sim_hal/faulty_estimator.hpp"
#include "sim_hal/scripted_joystick.hpp"
#include "sim_hal/sim_coil_drivers.hpp"
#include "sim_hal/sim_position_sensor.hpp"
#include "sim_hal/virtual_clock.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace ema::testing {
namespace {

using firmware::SupervisorState;

constexpr std::int64_t kNsPerS = 1'000'000'000;

firmware::Scenario one_axis() { return shipped("feasible_eq29_1d.toml"); }

/// The simulated drivers of the one-axis scenario's two coils, with the faults f.
struct Drivers {
  explicit Drivers(const sim::SimDriverFaults& f) : plant(firmware::plant_config(one_axis())), sim(plant, 2, f) {}
  sim::SimPlant plant;
  sim::SimCoilDrivers sim;
};

TEST(FaultWindows, NodeHeartbeatAndBusComeBackAtTheEndOfTheirWindows) {
  sim::SimDriverFaults f;
  f.heartbeat_stop_after_s = 1.0;
  f.heartbeat_stop_until_s = 2.0;
  f.bus_off_after_s = 1.0;
  f.bus_off_until_s = 2.0;
  Drivers d(f);
  sim::SimCoilDrivers& drivers = d.sim;
  EXPECT_TRUE(drivers.poll(kNsPerS / 2).all_healthy());
  const hal::DriverReport& during = drivers.poll(3 * kNsPerS / 2);
  EXPECT_FALSE(during.nodes[0].heartbeat_ok);
  EXPECT_TRUE(during.bus_off);
  // [from, until): at until the fault is over.
  EXPECT_TRUE(drivers.poll(2 * kNsPerS).all_healthy());
}

TEST(FaultWindows, EmergencyAndLeavingOperationalStayLatchedInTheNodeUntilItsReset) {
  sim::SimDriverFaults f;
  f.emergency_after_s = 1.0;
  f.emergency_until_s = 1.5;
  f.not_operational_after_s = 1.0;
  f.not_operational_until_s = 1.5;
  Drivers d(f);
  sim::SimCoilDrivers& drivers = d.sim;
  EXPECT_TRUE(drivers.poll(kNsPerS).nodes[0].emergency);
  // After the window the node still holds both, as a CANopen node does until an NMT reset.
  const hal::DriverReport& after = drivers.poll(3 * kNsPerS);
  EXPECT_TRUE(after.nodes[0].emergency);
  EXPECT_FALSE(after.nodes[0].operational);
  drivers.request_reset();
  EXPECT_TRUE(drivers.poll(3 * kNsPerS + 1'000'000).all_healthy());
}

TEST(FaultWindows, AResetWithinTheWindowLeavesTheEmergencyLatched) {
  sim::SimDriverFaults f;
  f.emergency_after_s = 1.0;  // no end: the permanent fault of emergency_after_s
  Drivers d(f);
  sim::SimCoilDrivers& drivers = d.sim;
  drivers.poll(kNsPerS);
  drivers.request_reset();
  EXPECT_TRUE(drivers.poll(2 * kNsPerS).nodes[0].emergency);
}

TEST(FaultWindows, EndToEndRejectionsStopCountingAtTheEndOfTheirWindow) {
  sim::SimDriverFaults f;
  f.e2e_rejections_per_s = 100.0;
  f.e2e_rejections_after_s = 1.0;
  f.e2e_rejections_until_s = 1.5;
  Drivers d(f);
  sim::SimCoilDrivers& drivers = d.sim;
  // 100 per second over the 0.5 s window: 50, and no more afterwards.
  EXPECT_EQ(drivers.poll(5 * kNsPerS / 4).e2e_rejected, 25u);
  EXPECT_EQ(drivers.poll(3 * kNsPerS).e2e_rejected, 50u);
}

TEST(FaultWindows, TrackerFreezesStopsAndSendsNanOnlyWithinItsWindows) {
  sim::SimSensorConfig c;
  c.rate_hz = 100.0;
  c.freeze_after_s = 1.0;
  c.freeze_until_s = 2.0;
  c.stop_after_s = 3.0;
  c.stop_until_s = 4.0;
  c.non_finite_after_s = 5.0;
  c.non_finite_until_s = 6.0;
  sim::SimPositionSensor sensor(c);
  const auto frame_at = [&sensor](double t_s, double x_m) -> std::optional<control::PositionMeasurement> {
    const auto t_ns = static_cast<std::int64_t>(std::llround(t_s * 1e9));
    control::AxisVector p = control::AxisVector::Zero();
    p[0] = x_m;
    sensor.capture(t_ns, p);
    sensor.set_now(t_ns);
    return sensor.poll();
  };
  EXPECT_EQ(frame_at(1.0, 1e-3)->position_m[0], 1e-3);  // frozen from its first frame on
  EXPECT_EQ(frame_at(1.5, 2e-3)->position_m[0], 1e-3);
  EXPECT_EQ(frame_at(2.0, 3e-3)->position_m[0], 3e-3);  // follows the robot again
  EXPECT_FALSE(frame_at(3.5, 4e-3).has_value());
  EXPECT_EQ(frame_at(4.0, 5e-3)->position_m[0], 5e-3);
  EXPECT_TRUE(std::isnan(frame_at(5.0, 6e-3)->position_m[0]));
  EXPECT_EQ(frame_at(6.0, 7e-3)->position_m[0], 7e-3);
}

TEST(FaultWindows, JoystickIsSilentOnlyWithinItsWindow) {
  sim::VirtualClock clock;
  const sim::JoystickKeyframe held{0.0, {}, true, false};
  sim::ScriptedJoystick js(clock, &held, 1, 1.0, 2.0);
  clock.set_ns(kNsPerS / 2);
  EXPECT_TRUE(js.read().deadman);
  clock.set_ns(3 * kNsPerS / 2);
  EXPECT_FALSE(js.read().connected);
  clock.set_ns(2 * kNsPerS);
  const hal::JoystickState back = js.read();
  EXPECT_TRUE(back.connected);
  EXPECT_TRUE(back.deadman);
}

TEST(FaultWindows, RunResetAfterTheHeartbeatCameBackTracksAgain) {
  firmware::Scenario cfg = one_axis();
  cfg.sim.duration_s = 8.0;
  cfg.sim.faults.heartbeat_stop_after_s = 3.0;
  cfg.sim.faults.heartbeat_stop_until_s = 3.5;
  // The operator: deadman held, released after the fault cleared, reset pressed, deadman again.
  sim::JoystickKeyframe reset{4.2, {}, false, true};
  cfg.sim.joystick = {{0.0, {}, true, false}, {4.0, {}, false, false}, reset, {4.3, {}, false, false},
                      {4.6, {}, true, false}};
  const SimRun r = run(cfg);
  const auto state_at = [&r](double t_s) {
    return static_cast<SupervisorState>(r.samples[static_cast<std::size_t>(std::llround(t_s * 1e3))].record.state);
  };
  EXPECT_EQ(state_at(2.9), SupervisorState::kTracking);
  EXPECT_EQ(state_at(3.0), SupervisorState::kFault);  // the first cycle of the window sees it
  EXPECT_EQ(state_at(4.1), SupervisorState::kFault);  // latched after the window, until the reset
  EXPECT_EQ(state_at(5.0), SupervisorState::kTracking);
  const auto& last = r.samples.back().record;
  EXPECT_EQ(last.fault_flags, 0u);
  EXPECT_GT(last.current_a.head(2).cwiseAbs().maxCoeff(), 0.0);  // holding the robot against the flow
}

TEST(FaultWindows, ResetRestartsTheEstimatorAFrozenTrackerMadeDiverge) {
  // The operator drives upstream while the tracker repeats one position for 2 s: the loop chases the
  // moving reference with a position that does not move, and when the stream thaws the estimator gates
  // every frame (diverged). The accepted reset starts it again from the next frame, so the run re-arms.
  // The frozen stream is only the means to a diverged estimator here: its own fault, which would latch
  // 0.1 s into the freeze and stop the loop before the estimator could diverge, is off
  // (Faults.FrozenStreamLatchesAtTheConfiguredRepeatCount tests it).
  firmware::Scenario cfg = one_axis();
  cfg.supervisor.position_frozen_frames = 0;
  cfg.sim.duration_s = 10.0;
  cfg.sim.sensor.freeze_after_s = 3.0;
  cfg.sim.sensor.freeze_until_s = 5.0;
  sim::JoystickKeyframe reset{6.2, {}, false, true};
  cfg.sim.joystick = {{0.0, {}, true, false}, {2.0, {-1.0}, true, false}, {6.0, {}, false, false}, reset,
                      {6.3, {}, false, false}, {6.6, {}, true, false}};
  const SimRun r = run(cfg);
  bool diverged = false;
  for (const auto& s : r.samples) diverged = diverged || (s.record.fault_flags & firmware::kFaultEstimator) != 0;
  ASSERT_TRUE(diverged) << "the frozen stream no longer makes the estimator diverge: this test proves nothing";
  EXPECT_EQ(static_cast<SupervisorState>(r.samples.back().record.state), SupervisorState::kTracking);
  EXPECT_EQ(r.samples.back().record.fault_flags, 0u);
}

TEST(FaultWindows, EstimateIsNanOnlyWithinItsWindow) {
  const firmware::Scenario cfg = one_axis();
  auto inner = firmware::make_measurement_estimator(cfg);
  sim::FaultyEstimator e(*inner, 1.0, 2.0);
  control::PositionMeasurement m;
  e.reset(m);
  const control::AxisVector u = control::AxisVector::Zero();
  e.propagate(kNsPerS / 2, u);
  EXPECT_TRUE(e.estimate().velocity_mps.allFinite());
  e.propagate(3 * kNsPerS / 2, u);
  EXPECT_TRUE(std::isnan(e.estimate().velocity_mps[0]));
  e.propagate(2 * kNsPerS, u);
  EXPECT_TRUE(e.estimate().velocity_mps.allFinite());
}

}  // namespace
}  // namespace ema::testing
