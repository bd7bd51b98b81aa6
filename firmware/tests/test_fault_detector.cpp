// The loop's fault detection on its own: each cycle's inputs to the supervisor's fault bits.
#include "firmware/fault_detector.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace ema::firmware {
namespace {

constexpr std::int64_t kMs = 1'000'000;

FaultDetectorConfig config() {
  FaultDetectorConfig c;
  c.axes = 2;
  c.period_ns = kMs;                 // 1 kHz
  c.position_timeout_ns = 50 * kMs;  // 50 ms
  c.workspace_min_m = control::AxisVector::Constant(-0.01);
  c.workspace_max_m = control::AxisVector::Constant(0.01);
  c.e2e_fault_count = 10.0;  // more than 10 rejections within 1 s
  c.e2e_window_ns = 1000 * kMs;
  return c;
}

control::PositionMeasurement at(double x, double y) {
  control::PositionMeasurement m;
  m.position_m[0] = x;
  m.position_m[1] = y;
  return m;
}

hal::DriverReport one_healthy_node() {
  hal::DriverReport r;
  r.node_count = 1;
  r.nodes[0].node_id = 1;
  r.nodes[0].heartbeat_ok = true;
  r.nodes[0].operational = true;
  return r;
}

TEST(FaultDetector, APositionOutsideTheBoxOnAnyAxisIsOutside) {
  FaultDetector d(config());
  d.on_measurement(0, at(0.0, 0.0101));  // y beyond +10 mm
  EXPECT_FALSE(d.position_acceptable());
  const std::uint32_t bits = d.detect(0, one_healthy_node(), SupervisorState::kIdle, {});
  EXPECT_EQ(bits, static_cast<std::uint32_t>(kFaultPositionOutside));
}

TEST(FaultDetector, ANonFiniteCoordinateIsNonFiniteAndNotAlsoOutside) {
  FaultDetector d(config());
  d.on_measurement(0, at(std::numeric_limits<double>::quiet_NaN(), 0.0));
  EXPECT_EQ(d.detect(0, one_healthy_node(), SupervisorState::kTracking, {}),
            static_cast<std::uint32_t>(kFaultPositionNonFinite));
}

TEST(FaultDetector, PositionFaultsWaitUntilTheDriversAreUp) {
  // Before the drivers answer nothing can be energized; the position is judged from idle on.
  FaultDetector d(config());
  d.on_measurement(0, at(0.5, 0.0));
  EXPECT_EQ(d.detect(0, one_healthy_node(), SupervisorState::kWaitingForDrivers, {}), 0u);
}

TEST(FaultDetector, StaleOnlyPastTheTimeoutAndOnlyInClosedLoop) {
  FaultDetector d(config());
  d.on_measurement(0, at(0.0, 0.0));
  CycleEvents closed;
  closed.closed_loop = true;
  EXPECT_EQ(d.detect(50 * kMs, one_healthy_node(), SupervisorState::kTracking, closed), 0u);  // exactly 50 ms
  EXPECT_TRUE(d.position_valid(50 * kMs));
  EXPECT_EQ(d.detect(50 * kMs + 1, one_healthy_node(), SupervisorState::kIdle, {}), 0u);  // open loop
  EXPECT_EQ(d.detect(50 * kMs + 1, one_healthy_node(), SupervisorState::kTracking, closed),
            static_cast<std::uint32_t>(kFaultPositionStale));
  EXPECT_FALSE(d.position_valid(50 * kMs + 1));
}

TEST(FaultDetector, E2eRejectionsFaultOnlyAboveTheCountPerWindow) {
  // The bucket leaks 10 per 1 s, 0.01 per 1 ms cycle. 10 rejections at once fill it to 10: not more
  // than the count, no fault. One more in the next cycle: 10 - 0.01 + 1 = 10.99 > 10, fault.
  FaultDetector d(config());
  hal::DriverReport r = one_healthy_node();
  r.e2e_rejected = 10;
  EXPECT_EQ(d.detect(0, r, SupervisorState::kIdle, {}), 0u);
  r.e2e_rejected = 11;
  EXPECT_EQ(d.detect(kMs, r, SupervisorState::kIdle, {}), static_cast<std::uint32_t>(kFaultE2e));
}

TEST(FaultDetector, E2eRejectionsSpreadBelowTheLeakNeverFault) {
  // 9 rejections per second, one every 111 ms, for 10 s: the bucket never holds more than 1.
  FaultDetector d(config());
  hal::DriverReport r = one_healthy_node();
  for (std::int64_t t = 0; t < 10'000 * kMs; t += kMs) {
    r.e2e_rejected = static_cast<std::uint64_t>(t / (111 * kMs));
    ASSERT_EQ(d.detect(t, r, SupervisorState::kTracking, {}) & kFaultE2e, 0u) << "at " << t << " ns";
  }
}

TEST(FaultDetector, ANodeNotOperationalIsAFaultOnlyWhileTheLoopKeepsTheDriversRunning) {
  FaultDetector d(config());
  hal::DriverReport r = one_healthy_node();
  r.nodes[0].operational = false;  // alive, heartbeat fresh, pre-operational
  for (SupervisorState s : {SupervisorState::kIdle, SupervisorState::kTracking, SupervisorState::kHold})
    EXPECT_EQ(d.detect(0, r, s, {}), static_cast<std::uint32_t>(kFaultDriverNotOperational)) << to_string(s);
  for (SupervisorState s : {SupervisorState::kWaitingForDrivers, SupervisorState::kFault, SupervisorState::kShutdown})
    EXPECT_EQ(d.detect(0, r, s, {}), 0u) << to_string(s);
}

TEST(FaultDetector, ALostHeartbeatIsTheHeartbeatBitOnceTheDriversAreUp) {
  FaultDetector d(config());
  hal::DriverReport r = one_healthy_node();
  r.nodes[0].heartbeat_ok = false;
  r.nodes[0].operational = false;
  EXPECT_EQ(d.detect(0, r, SupervisorState::kWaitingForDrivers, {}), 0u);
  EXPECT_EQ(d.detect(0, r, SupervisorState::kTracking, {}), static_cast<std::uint32_t>(kFaultDriverHeartbeat));
}

TEST(FaultDetector, TheLoopsOwnEventsAreReportedAsTheirBits) {
  FaultDetector d(config());
  d.on_measurement(0, at(0.0, 0.0));
  CycleEvents e;
  e.closed_loop = true;
  e.overrun = true;
  e.non_finite_output = true;
  e.estimator_unhealthy = true;
  EXPECT_EQ(d.detect(0, one_healthy_node(), SupervisorState::kTracking, e),
            static_cast<std::uint32_t>(kFaultOverrun | kFaultNonFiniteOutput | kFaultEstimator));
  hal::DriverReport r = one_healthy_node();
  r.interface_down = true;
  EXPECT_EQ(d.detect(0, r, SupervisorState::kIdle, {}), static_cast<std::uint32_t>(kFaultBus));
}

TEST(firmware_FaultDetector, AnotherSenderOnTheControllersIdentifiersIsAFaultInEveryState) {
  FaultDetector d(config());
  hal::DriverReport r = one_healthy_node();
  EXPECT_EQ(d.detect(0, r, SupervisorState::kWaitingForDrivers, {}), 0U);
  // One forged frame counted since the previous cycle: the fault, already while waiting for the drivers.
  r.foreign_sender = 1;
  EXPECT_EQ(d.detect(kMs, r, SupervisorState::kWaitingForDrivers, {}),
            static_cast<std::uint32_t>(kFaultForeignSender));
  // Nothing new: no new detection (the supervisor keeps it latched).
  EXPECT_EQ(d.detect(2 * kMs, r, SupervisorState::kFault, {}), 0U);
  r.foreign_sender = 2;
  EXPECT_EQ(d.detect(3 * kMs, r, SupervisorState::kTracking, {}), static_cast<std::uint32_t>(kFaultForeignSender));
}

TEST(firmware_FaultDetector, ALatchedEmergencyOfANodeBeingResetIsNoNewFault) {
  FaultDetector d(config());
  hal::DriverReport r = one_healthy_node();
  r.nodes[0].emergency = true;
  EXPECT_EQ(d.detect(0, r, SupervisorState::kFault, {}), static_cast<std::uint32_t>(kFaultDriverEmergency));
  // The operator's reset sent NMT reset: until its boot-up the node's emergency is the one being cleared.
  r.nodes[0].restarting = true;
  EXPECT_EQ(d.detect(kMs, r, SupervisorState::kWaitingForDrivers, {}), 0U);
}

TEST(firmware_FaultDetector, AFloodedBusIsAFaultInEveryStateWhileTheLoadStaysAtTheLimit) {
  FaultDetector d(config());
  hal::DriverReport r = one_healthy_node();
  r.bus_load = 0.5;
  EXPECT_EQ(d.detect(0, r, SupervisorState::kWaitingForDrivers, {}), 0U);
  // The bus measured at its limit (CanCoilBus sets bus_overloaded): the fault, whatever the state, and
  // detected again every cycle the flood lasts (an operator reset during it latches it again).
  r.bus_load = 0.95;
  r.bus_overloaded = true;
  for (const SupervisorState s : {SupervisorState::kWaitingForDrivers, SupervisorState::kIdle,
                                  SupervisorState::kTracking, SupervisorState::kFault})
    EXPECT_EQ(d.detect(kMs, r, s, {}), static_cast<std::uint32_t>(kFaultBusLoad));
  r.bus_overloaded = false;
  EXPECT_EQ(d.detect(2 * kMs, r, SupervisorState::kIdle, {}), 0U);
}

// A frozen stream: position_frozen_frames measurements in a row, each equal to the one before on every
// axis, while the law runs. One frame first, then repeats 1 .. N: the N-th repeat is the fault.
TEST(firmware_FaultDetector, AStreamRepeatingOnePositionExactlyIsFrozenAtTheConfiguredCountInClosedLoop) {
  FaultDetectorConfig c = config();
  c.position_frozen_frames = 10;
  FaultDetector d(c);
  CycleEvents closed;
  closed.closed_loop = true;
  std::int64_t t = 0;
  const auto frame = [&](double x, double y) {
    t += 10 * kMs;
    d.on_measurement(t, at(x, y));
    return d.detect(t, one_healthy_node(), SupervisorState::kTracking, closed);
  };
  EXPECT_EQ(frame(1e-3, 2e-3), 0u);
  for (int k = 1; k < 10; ++k) EXPECT_EQ(frame(1e-3, 2e-3), 0u) << "repeat " << k;
  EXPECT_EQ(d.repeated_frames(), 9);
  // In open loop the count goes on but nothing is driven: no fault (as for a stale stream).
  t += 10 * kMs;
  d.on_measurement(t, at(1e-3, 2e-3));
  EXPECT_EQ(d.detect(t, one_healthy_node(), SupervisorState::kIdle, {}), 0u);
  EXPECT_EQ(d.detect(t, one_healthy_node(), SupervisorState::kTracking, closed), static_cast<std::uint32_t>(kFaultPositionFrozen));
  // One axis moving by the smallest step a double takes starts the count again.
  EXPECT_EQ(frame(1e-3, std::nextafter(2e-3, 1.0)), 0u);
  EXPECT_EQ(d.repeated_frames(), 0);
}

TEST(firmware_FaultDetector, NonFiniteRepeatsAreNotFrozenAndZeroFramesNeverFreezes) {
  FaultDetectorConfig c = config();
  c.position_frozen_frames = 2;
  CycleEvents closed;
  closed.closed_loop = true;
  {
    // A NaN never equals itself: a NaN stream is the non-finite fault alone.
    FaultDetector d(c);
    for (int k = 0; k < 5; ++k) d.on_measurement(k * 10 * kMs, at(std::numeric_limits<double>::quiet_NaN(), 0.0));
    EXPECT_EQ(d.repeated_frames(), 0);
    EXPECT_EQ(d.detect(40 * kMs, one_healthy_node(), SupervisorState::kTracking, closed),
              static_cast<std::uint32_t>(kFaultPositionNonFinite));
  }
  {
    c.position_frozen_frames = 0;
    FaultDetector d(c);
    for (int k = 0; k < 100; ++k) d.on_measurement(k * 10 * kMs, at(0.0, 0.0));
    EXPECT_EQ(d.repeated_frames(), 99);
    EXPECT_EQ(d.detect(990 * kMs, one_healthy_node(), SupervisorState::kTracking, closed), 0u);
  }
}

}  // namespace
}  // namespace ema::firmware
