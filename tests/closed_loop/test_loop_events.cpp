// The loop's events (docs/event-log.md) from faults injected through the simulated HAL: each latched bit is
// one event with the figures that tripped it, before the state change it causes; every edge of the reset
// button is an event that says whether it reset and why not.
#include "closed_loop/sim_fixture.hpp"

#include "firmware/supervisor.hpp"
#include "hal/event_sink.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace ema::testing {
namespace {

using firmware::SupervisorState;

class CollectingSink final : public hal::EventSink {
 public:
  CollectingSink() { events.reserve(1024); }
  void record(const hal::EventRecord& e) override { events.push_back(e); }
  std::vector<hal::EventRecord> events;
};

std::vector<hal::EventRecord> events_of(const firmware::Scenario& cfg) {
  CollectingSink sink;
  (void)firmware::run_simulation(cfg, {}, nullptr, {}, &sink);
  return sink.events;
}

const hal::EventRecord* first_fault(const std::vector<hal::EventRecord>& ev, std::uint32_t bit) {
  for (const auto& e : ev)
    if (e.kind == hal::EventKind::kFault && e.fault_bits == bit) return &e;
  return nullptr;
}

TEST(LoopEvents, AStaleTrackerIsOneFaultEventWithItsAgeAndTimeoutThenTheStateChange) {
  firmware::Scenario cfg = shipped("feasible_eq29_1d.toml");
  cfg.sim.duration_s = 6.0;
  cfg.sim.sensor.stop_after_s = 5.0;
  const std::vector<hal::EventRecord> ev = events_of(cfg);
  const hal::EventRecord* f = first_fault(ev, firmware::kFaultPositionStale);
  ASSERT_NE(f, nullptr);
  // Stale is detected in the first cycle whose age exceeds the timeout, and cycles are one period apart:
  // timeout < age <= timeout + period.
  const double timeout_s = cfg.supervisor.position_timeout_s;
  EXPECT_EQ(f->figure[1], timeout_s);
  EXPECT_GT(f->figure[0], timeout_s);
  EXPECT_LE(f->figure[0], timeout_s + cfg.period_s() + 1e-12);
  EXPECT_EQ(f->prev_state, static_cast<std::uint8_t>(SupervisorState::kTracking));
  // The next event is the state change the fault caused, in the same cycle.
  ASSERT_LT(f + 1, ev.data() + ev.size());
  const hal::EventRecord& next = *(f + 1);
  EXPECT_EQ(next.kind, hal::EventKind::kState);
  EXPECT_EQ(next.state, static_cast<std::uint8_t>(SupervisorState::kFault));
  EXPECT_EQ(next.t_ns, f->t_ns);
}

TEST(LoopEvents, AWorkspaceFaultCarriesThePositionThatLeftTheBox) {
  firmware::Scenario cfg = shipped("feasible_eq29_1d.toml");
  cfg.sim.duration_s = 3.0;
  cfg.supervisor.workspace_min_m[0] = -1e-3;  // the script drives the robot 2 mm upstream from 1 s on
  cfg.supervisor.workspace_max_m[0] = 1e-3;
  const std::vector<hal::EventRecord> ev = events_of(cfg);
  const hal::EventRecord* f = first_fault(ev, firmware::kFaultPositionOutside);
  ASSERT_NE(f, nullptr);
  EXPECT_GT(std::abs(f->figure[0]), 1e-3);
  EXPECT_TRUE(std::isnan(f->figure[1]));  // one axis: no y
}

TEST(LoopEvents, AResetWithTheDeadmanHeldIsRefusedAndOneAfterItsReleaseIsAccepted) {
  firmware::Scenario cfg = shipped("feasible_eq29_1d.toml");
  cfg.sim.duration_s = 3.0;
  cfg.sim.estimate_non_finite_after_s = 1.0;  // the law's output NaN once: latched, not present afterwards
  using K = sim::JoystickKeyframe;
  cfg.sim.joystick = {K{0.0, {}, true, false}, K{1.5, {}, true, true}, K{1.7, {}, true, false},
                      K{2.0, {}, false, true}, K{2.2, {}, false, false}};
  const std::vector<hal::EventRecord> ev = events_of(cfg);
  std::vector<const hal::EventRecord*> resets;
  for (const auto& e : ev)
    if (e.kind == hal::EventKind::kReset) resets.push_back(&e);
  ASSERT_EQ(resets.size(), 2u);  // two presses, two edges
  EXPECT_EQ(resets[0]->code, static_cast<std::int64_t>(hal::ResetRefusal::kDeadmanHeld));
  EXPECT_EQ(resets[0]->state, static_cast<std::uint8_t>(SupervisorState::kFault));
  EXPECT_EQ(resets[1]->code, static_cast<std::int64_t>(hal::ResetRefusal::kAccepted));
  EXPECT_EQ(resets[1]->state, static_cast<std::uint8_t>(SupervisorState::kWaitingForDrivers));
  // The press is scripted at 2.0 s: the first cycle at or after it sees the edge.
  EXPECT_EQ(resets[1]->t_ns, 2'000'000'000);
  ASSERT_LT(resets[1] + 1, ev.data() + ev.size());
  const hal::EventRecord& next = *(resets[1] + 1);
  EXPECT_EQ(next.kind, hal::EventKind::kState);
  EXPECT_EQ(next.prev_state, static_cast<std::uint8_t>(SupervisorState::kFault));
  EXPECT_EQ(next.state, static_cast<std::uint8_t>(SupervisorState::kWaitingForDrivers));
  ASSERT_NE(first_fault(ev, firmware::kFaultNonFiniteOutput), nullptr);
}

TEST(LoopEvents, AFaultFreeRunHasOnlyItsStateChangesInTimeOrder) {
  firmware::Scenario cfg = shipped("feasible_eq29_1d.toml");
  cfg.sim.duration_s = 2.0;
  const std::vector<hal::EventRecord> ev = events_of(cfg);
  ASSERT_GE(ev.size(), 2u);
  // boot -> idle in the first cycle (drivers up at once in simulation), then tracking once armed.
  EXPECT_EQ(ev[0].prev_state, static_cast<std::uint8_t>(SupervisorState::kBoot));
  EXPECT_EQ(ev.back().state, static_cast<std::uint8_t>(SupervisorState::kTracking));
  for (std::size_t k = 0; k < ev.size(); ++k) {
    EXPECT_EQ(ev[k].kind, hal::EventKind::kState);
    if (k > 0) {
      EXPECT_GE(ev[k].t_ns, ev[k - 1].t_ns);
    }
  }
}

}  // namespace
}  // namespace ema::testing
