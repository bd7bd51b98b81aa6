#include "firmware/supervisor.hpp"

#include <gtest/gtest.h>

namespace ema::firmware {
namespace {

SupervisorInputs healthy(bool deadman) {
  SupervisorInputs in;
  in.drivers_ready = true;
  in.position_valid = true;
  in.estimator_ready = true;
  in.deadman = deadman;
  return in;
}

TEST(Supervisor, BootsThroughWaitingForDriversToIdle) {
  Supervisor s;
  SupervisorInputs in;  // no driver yet
  EXPECT_EQ(s.step(in).state, SupervisorState::kWaitingForDrivers);
  EXPECT_FALSE(s.step(in).closed_loop);
  in.drivers_ready = true;
  EXPECT_EQ(s.step(in).state, SupervisorState::kIdle);
}

TEST(Supervisor, DeadmanArmsTrackingOnlyWithPositionAndEstimator) {
  Supervisor s;
  SupervisorInputs in = healthy(true);
  in.position_valid = false;
  s.step(in);
  EXPECT_EQ(s.step(in).state, SupervisorState::kIdle);
  in.position_valid = true;
  const SupervisorDecision& d = s.step(in);
  EXPECT_EQ(d.state, SupervisorState::kTracking);
  EXPECT_TRUE(d.start_tracking);
  EXPECT_TRUE(d.closed_loop);
  EXPECT_TRUE(d.operator_moves);
  EXPECT_FALSE(s.step(in).start_tracking);  // only on entry
}

TEST(Supervisor, ReleasingTheDeadmanHoldsAndPressingResumes) {
  Supervisor s;
  s.step(healthy(true));
  s.step(healthy(true));
  const SupervisorDecision& h = s.step(healthy(false));
  EXPECT_EQ(h.state, SupervisorState::kHold);
  EXPECT_TRUE(h.closed_loop);        // the robot is held
  EXPECT_FALSE(h.operator_moves);    // the reference decelerates to a stop
  const SupervisorDecision& t = s.step(healthy(true));
  EXPECT_EQ(t.state, SupervisorState::kTracking);
  EXPECT_FALSE(t.start_tracking);    // resuming from hold keeps the reference (bumpless)
}

TEST(Supervisor, AnyFaultLatchesTheSafeStateInTheSameCycle) {
  Supervisor s;
  s.step(healthy(true));
  s.step(healthy(true));
  SupervisorInputs in = healthy(true);
  in.faults = kFaultDriverHeartbeat;
  const SupervisorDecision& d = s.step(in);
  EXPECT_EQ(d.state, SupervisorState::kFault);
  EXPECT_TRUE(d.safe_state);
  EXPECT_FALSE(d.closed_loop);
  EXPECT_EQ(d.latched_faults, kFaultDriverHeartbeat);
  // The condition going away does not clear it.
  EXPECT_EQ(s.step(healthy(true)).state, SupervisorState::kFault);
}

TEST(Supervisor, ResetClearsOnlyWithDeadmanReleasedAndNoFaultPresent) {
  Supervisor s;
  s.step(healthy(false));
  SupervisorInputs in = healthy(false);
  in.faults = kFaultBus;
  s.step(in);
  // Reset while the fault is still present: refused.
  in.reset_request = true;
  EXPECT_EQ(s.step(in).state, SupervisorState::kFault);
  in.reset_request = false;
  s.step(in);
  // Fault gone, reset pressed with the deadman held: refused.
  SupervisorInputs r = healthy(true);
  r.reset_request = true;
  EXPECT_EQ(s.step(r).state, SupervisorState::kFault);
  // Reset is an edge: release, then press with the deadman released.
  r.reset_request = false;
  r.deadman = false;
  s.step(r);
  r.reset_request = true;
  const SupervisorDecision& d = s.step(r);
  EXPECT_EQ(d.state, SupervisorState::kWaitingForDrivers);
  EXPECT_TRUE(d.reset_drivers);
  EXPECT_EQ(d.latched_faults, 0u);
}

TEST(Supervisor, AResetIsAcceptedWhileOnlyWhatTheDriversRestartClearsIsPresent) {
  // A driver latched by its watchdog keeps its emergency until the NMT reset that only an accepted reset
  // sends: present alone, it must not refuse the reset; with any other fault present it still does.
  for (const std::uint32_t clearable : {static_cast<std::uint32_t>(kFaultDriverEmergency),
                                        static_cast<std::uint32_t>(kFaultDriverNotOperational)}) {
    Supervisor s;
    s.step(healthy(false));
    SupervisorInputs in = healthy(false);
    in.faults = clearable | kFaultBus;
    s.step(in);
    in.reset_request = true;
    EXPECT_EQ(s.step(in).state, SupervisorState::kFault);
    in.reset_request = false;
    s.step(in);
    in.faults = clearable;
    in.reset_request = true;
    const SupervisorDecision& d = s.step(in);
    EXPECT_EQ(d.state, SupervisorState::kWaitingForDrivers);
    EXPECT_TRUE(d.reset_drivers);
  }
}

TEST(Supervisor, ShutdownWinsOverEverything) {
  Supervisor s;
  s.step(healthy(true));
  s.step(healthy(true));
  SupervisorInputs in = healthy(true);
  in.shutdown_request = true;
  const SupervisorDecision& d = s.step(in);
  EXPECT_EQ(d.state, SupervisorState::kShutdown);
  EXPECT_TRUE(d.safe_state);
  in.shutdown_request = false;
  EXPECT_EQ(s.step(in).state, SupervisorState::kShutdown);  // no way back
}

TEST(Supervisor, DescribesFaultBitsByName) {
  char buf[256];
  EXPECT_STREQ(describe_faults(kFaultBus | kFaultE2e, buf, sizeof buf), "bus,e2e");
  EXPECT_STREQ(describe_faults(0, buf, sizeof buf), "none");
  EXPECT_STREQ(describe_faults(kFaultDriverNotOperational | kFaultOverrun, buf, sizeof buf),
               "overrun,driver-not-operational");
}

}  // namespace
}  // namespace ema::firmware
