// The whole loop cycle allocates nothing once running: supervisor, estimator (EKF with its latency
// history), shaper, law, cap, allocation, the simulated HAL and the telemetry sink. The counter is read at
// every cycle's telemetry record, so the difference between two records is everything one cycle did;
// Eigen's heap is forbidden from the second cycle on (EIGEN_RUNTIME_NO_MALLOC aborts on any use).
#include "closed_loop/sim_fixture.hpp"
#include "firmware/rt/ring_event_sink.hpp"
#include "firmware/supervisor.hpp"
#include "firmware/sim/paced_run.hpp"
#include "tests/support/counting_new.hpp"

#include <gtest/gtest.h>

#include <memory>

namespace ema::testing {
namespace {

long allocations_during_cycles(const firmware::Scenario& cfg, std::uint64_t* cycles,
                               hal::EventSink* events = nullptr) {
  long worst = 0;
  long last = -1;
  std::uint64_t n = 0;
  firmware::run_simulation(cfg, [&](const firmware::LogRow&) {
    const long now = allocations();
    if (last >= 0) worst = std::max(worst, now - last);
    last = allocations();  // after the reads above, which allocate nothing either
    if (++n == 1) Eigen::internal::set_is_malloc_allowed(false);
  }, nullptr, {}, events);
  Eigen::internal::set_is_malloc_allowed(true);
  *cycles = n;
  return worst;
}

TEST(LoopNoAlloc, EveryCycleOfAFeasibleRunAllocatesNothing) {
  firmware::Scenario cfg = shipped("feasible_eq29_2d.toml");
  cfg.sim.duration_s = 5.0;
  std::uint64_t cycles = 0;
  EXPECT_EQ(allocations_during_cycles(cfg, &cycles), 0);
  EXPECT_GT(cycles, 4000u);
}

TEST(LoopNoAlloc, TheFaultPathAllocatesNothing) {
  firmware::Scenario cfg = shipped("feasible_eq29_1d.toml");
  cfg.sim.duration_s = 3.0;
  cfg.sim.faults.heartbeat_stop_after_s = 1.5;  // tracking, then the latched fault and zero current
  std::uint64_t cycles = 0;
  EXPECT_EQ(allocations_during_cycles(cfg, &cycles), 0);
  EXPECT_GT(cycles, 2000u);
}

TEST(LoopNoAlloc, PushingTheEventsOfStateChangesAndFaultsAllocatesNothing) {
  // The event log's producer side (docs/event-log.md): the state changes up to tracking, the heartbeat
  // fault with its figures and its state change, each pushed into the ring the writer thread drains. No
  // writer runs here, so every event stays in the ring and is counted.
  firmware::Scenario cfg = shipped("feasible_eq29_1d.toml");
  cfg.sim.duration_s = 3.0;
  cfg.sim.faults.heartbeat_stop_after_s = 1.5;
  auto ring = std::make_unique<firmware::rt::EventRing>();
  firmware::rt::RingEventSink sink(*ring);
  std::uint64_t cycles = 0;
  EXPECT_EQ(allocations_during_cycles(cfg, &cycles, &sink), 0);
  EXPECT_GT(cycles, 2000u);
  // The simulated drivers are up at once, so the first cycle goes from boot to idle (one state change: the
  // supervisor passes through waiting for drivers within the cycle); idle -> tracking once armed; the
  // heartbeat fault; tracking -> fault in the same cycle: 4 events.
  EXPECT_EQ(ring->pushed(), 4u);
  EXPECT_EQ(ring->dropped(), 0u);
}

TEST(LoopNoAlloc, TheInjectedFaultPathsAllocateNothing) {
  // A stream of end-to-end rejections below the leak, then the estimator's NaN velocity (refused by the
  // law's guard, latched), then NaN positions from the tracker while in the fault state.
  firmware::Scenario cfg = shipped("feasible_eq29_1d.toml");
  cfg.sim.duration_s = 3.0;
  cfg.sim.faults.e2e_rejections_per_s = 5.0;
  cfg.sim.estimate_non_finite_after_s = 1.5;
  cfg.sim.sensor.non_finite_after_s = 2.0;
  std::uint64_t cycles = 0;
  EXPECT_EQ(allocations_during_cycles(cfg, &cycles), 0);
  EXPECT_GT(cycles, 2000u);
}

TEST(LoopNoAlloc, AFaultThatClearsAndTheOperatorsResetAllocateNothing) {
  // A driver's emergency over a window (sim_hal/fault_window.hpp), then the operator's reset, which sends
  // the drivers' NMT reset, and the loop arming and tracking again (the soak's cycle, docs/soak.md).
  firmware::Scenario cfg = shipped("feasible_eq29_1d.toml");
  cfg.sim.duration_s = 3.0;
  cfg.sim.faults.emergency_after_s = 1.0;
  cfg.sim.faults.emergency_until_s = 1.3;
  sim::JoystickKeyframe reset{1.6, {}, false, true};
  cfg.sim.joystick = {{0.0, {}, true, false}, {1.5, {}, false, false}, reset, {1.7, {}, false, false},
                      {2.0, {}, true, false}};
  std::uint64_t cycles = 0;
  EXPECT_EQ(allocations_during_cycles(cfg, &cycles), 0);
  EXPECT_GT(cycles, 2000u);
  // The same run went through the fault and the reset and tracks at its end: the path was taken.
  const SimRun r = run(cfg);
  EXPECT_EQ(r.samples[1200].record.state, static_cast<std::uint8_t>(firmware::SupervisorState::kFault));
  EXPECT_EQ(r.samples.back().record.state, static_cast<std::uint8_t>(firmware::SupervisorState::kTracking));
}

TEST(LoopNoAlloc, APacedRunPublishingTelemetryAllocatesNothingOnTheLoopThread) {
  // ema-controller --realtime: the fixed-rate runner, the session's step and the hand-over to the logger
  // thread, which writes the CSV and publishes the telemetry stream (those allocate on their own thread).
  firmware::Scenario cfg = shipped("feasible_eq29_2d.toml");
  cfg.sim.duration_s = 0.5;
  cfg.runtime.priority = 0;  // this test's thread stays at the default policy for the tests after it
  cfg.runtime.lock_memory = false;
  cfg.runtime.hold_cpu_dma_latency = false;
  long worst = 0, last = -1;
  std::uint64_t n = 0;
  const std::atomic<bool> stop{false};
  auto events = std::make_unique<firmware::rt::EventRing>();  // the event log's ring, with no writer here
  firmware::rt::RingEventSink event_sink(*events);
  const firmware::PacedRunReport report = firmware::run_paced(cfg, nullptr, stop, [&](const firmware::LogRow&) {
    const long now = thread_allocations();
    if (last >= 0) worst = std::max(worst, now - last);
    last = thread_allocations();
    ++n;
  }, &event_sink);
  EXPECT_EQ(worst, 0);
  // 0.5 s at 1 kHz: 501 cycles, fewer where a loaded machine (or qemu) makes the runner skip due instants;
  // each one is a full cycle of the loop thread.
  EXPECT_GT(n, 100u);
  EXPECT_NE(report.telemetry.find("samples"), std::string::npos) << report.telemetry;
  EXPECT_GE(events->pushed(), 2u);  // boot -> waiting for drivers -> idle at least, pushed from the loop thread
}

TEST(LoopNoAlloc, TheCounterSeesAnAllocationInACycle) {
  // Not vacuous: an observer that allocates once per cycle is seen.
  firmware::Scenario cfg = shipped("feasible_eq29_1d.toml");
  cfg.sim.duration_s = 0.05;
  long worst = 0, last = -1;
  firmware::run_simulation(cfg, [&](const firmware::LogRow&) {
    const long now = allocations();
    if (last >= 0) worst = std::max(worst, now - last);
    delete new int(1);
    last = allocations() - 1;  // count the probe's own new toward the next cycle
  });
  EXPECT_GE(worst, 1);
}

}  // namespace
}  // namespace ema::testing
