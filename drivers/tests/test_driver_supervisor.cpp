// Receive-side supervision: heartbeats, status, emergencies, rejections and bus state.
#include "drivers/can/driver_supervisor.hpp"

#include <gtest/gtest.h>

namespace ema::drivers::can {
namespace {

constexpr std::int64_t kMs = 1'000'000;

CanLinkConfig two_nodes() {
  CanLinkConfig c;
  c.node_ids = {3, 4};
  c.coils = {{3, 0}, {3, 1}, {4, 0}};
  return c;  // heartbeat 100 ms x 3 = 300 ms consumer timeout
}

Frame heartbeat(std::uint8_t node, std::uint8_t counter, NodeState s = NodeState::kOperational) {
  return encode(Heartbeat{node, s, 0, counter});
}

TEST(drivers_DriverSupervisor, NodeIsUnhealthyBeforeItsFirstHeartbeat) {
  DriverSupervisor sup(two_nodes());
  const auto& r = sup.update(0);
  EXPECT_EQ(r.node_count, 2);
  EXPECT_EQ(r.nodes[0].node_id, 3);
  EXPECT_FALSE(r.nodes[0].heartbeat_ok);
  EXPECT_FALSE(r.all_healthy());
}

TEST(drivers_DriverSupervisor, HeartbeatsOfEveryNodeMakeTheLinkHealthy) {
  DriverSupervisor sup(two_nodes());
  sup.on_frame(heartbeat(3, 0), 10 * kMs);
  sup.on_frame(heartbeat(4, 0), 10 * kMs);
  const auto& r = sup.update(20 * kMs);
  EXPECT_TRUE(r.all_healthy());
  EXPECT_EQ(r.nodes[1].state, static_cast<std::uint8_t>(NodeState::kOperational));
  EXPECT_EQ(r.nodes[1].last_heartbeat_ns, 10 * kMs);
}

TEST(drivers_DriverSupervisor, HeartbeatTimesOutAfterThreeProducerPeriods) {
  // Consumer timeout = 3 x 100 ms = 300 ms after the last heartbeat.
  DriverSupervisor sup(two_nodes());
  sup.on_frame(heartbeat(3, 0), 0);
  EXPECT_TRUE(sup.update(300 * kMs).nodes[0].heartbeat_ok);
  EXPECT_FALSE(sup.update(300 * kMs + 1).nodes[0].heartbeat_ok);
}

TEST(drivers_DriverSupervisor, StatusIsAppliedPerChannelWithItsScale) {
  // 1234 counts x 0.01 A = 12.34 A; 200 x 0.25 V = 50 V.
  DriverSupervisor sup(two_nodes());
  sup.on_frame(encode(Status{4, 0, 1234, 41, 0, 200, 0}), 5 * kMs);
  const ChannelTelemetry& t = sup.channel(1, 0);
  EXPECT_TRUE(t.valid);
  EXPECT_DOUBLE_EQ(t.current_a, 12.34);
  EXPECT_EQ(t.temperature_c, 41);
  EXPECT_DOUBLE_EQ(t.supply_v, 50.0);
  EXPECT_EQ(t.received_ns, 5 * kMs);
}

TEST(drivers_DriverSupervisor, CorruptedFrameIsCountedAndNotApplied) {
  DriverSupervisor sup(two_nodes());
  Frame f = encode(Status{4, 0, 1234, 41, 0, 200, 0});
  f.data[0] ^= 0x80;
  sup.on_frame(f, 0);
  EXPECT_FALSE(sup.channel(1, 0).valid);
  EXPECT_EQ(sup.report().e2e_rejected, 1U);
  EXPECT_EQ(sup.counters().e2e_wrong_crc, 1U);
}

TEST(drivers_DriverSupervisor, RepeatedHeartbeatIsRejected) {
  DriverSupervisor sup(two_nodes());
  sup.on_frame(heartbeat(3, 5), 0);
  sup.on_frame(heartbeat(3, 5), 50 * kMs);
  EXPECT_EQ(sup.counters().e2e_repeated, 1U);
  EXPECT_EQ(sup.report().nodes[0].last_heartbeat_ns, 0);  // the repeat did not refresh liveness
}

TEST(drivers_DriverSupervisor, CounterJumpIsWrongSequence) {
  // Default max delta 2: 5 -> 9 is a jump of 4.
  DriverSupervisor sup(two_nodes());
  sup.on_frame(heartbeat(3, 5), 0);
  sup.on_frame(heartbeat(3, 9), 0);
  EXPECT_EQ(sup.counters().e2e_wrong_sequence, 1U);
  EXPECT_EQ(sup.report().e2e_rejected, 1U);
}

TEST(drivers_DriverSupervisor, UnconfiguredNodeAndForeignIdentifiersAreUnknown) {
  DriverSupervisor sup(two_nodes());
  sup.on_frame(heartbeat(9, 0), 0);
  sup.on_frame(Frame{0x123, 0, false, {}}, 0);
  EXPECT_EQ(sup.report().rx_unknown, 2U);
  EXPECT_EQ(sup.counters().unknown_id, 2U);
  EXPECT_EQ(sup.report().foreign_sender, 0U);
}

TEST(drivers_DriverSupervisor, FramesOnTheControllersIdentifiersAreAnotherSender) {
  // The controller's socket never receives what it sends, so each of these came from somebody else:
  // SYNC, NMT, a setpoint group, the FD setpoint frame and the controller's own heartbeat (node 0x7F).
  DriverSupervisor sup(two_nodes());
  sup.on_frame(encode(Sync{0}), 0);
  sup.on_frame(encode(Nmt{NmtCommand::kStart, 0}), 0);
  sup.on_frame(Frame{setpoint_group_id(1), 8, false, {}}, 0);
  sup.on_frame(Frame{kIdSetpointFd, 32, true, {}}, 0);
  sup.on_frame(heartbeat(two_nodes().controller_node_id, 0), 0);
  EXPECT_EQ(sup.report().foreign_sender, 5U);
  EXPECT_EQ(sup.report().foreign_sender_id, heartbeat_id(0x7F));
  EXPECT_EQ(sup.report().rx_unknown, 0U);
  // A configured node's heartbeat is not.
  sup.on_frame(heartbeat(3, 0), 0);
  EXPECT_EQ(sup.report().foreign_sender, 5U);
}

TEST(drivers_DriverSupervisor, WrongLengthIsCountedAsUnknown) {
  DriverSupervisor sup(two_nodes());
  Frame f = heartbeat(3, 0);
  f.len = 1;
  sup.on_frame(f, 0);
  EXPECT_EQ(sup.report().rx_unknown, 1U);
  EXPECT_EQ(sup.counters().wrong_length, 1U);
}

TEST(drivers_DriverSupervisor, EmergencyIsLatchedUntilAnErrorReset) {
  DriverSupervisor sup(two_nodes());
  sup.on_frame(heartbeat(3, 0), 0);
  sup.on_frame(heartbeat(4, 0), 0);
  sup.on_frame(encode(Emcy{4, emcy_code::kOverTemperature, error_register::kTemperature, 0, 95, 0}), 0);
  const auto& r = sup.update(1);
  EXPECT_TRUE(r.nodes[1].emergency);
  EXPECT_EQ(r.nodes[1].emergency_code, emcy_code::kOverTemperature);
  EXPECT_FALSE(r.all_healthy());
  sup.on_frame(encode(Emcy{4, emcy_code::kNoError, 0, kEmcyWholeNode, 0, 1}), 0);
  EXPECT_FALSE(sup.update(2).nodes[1].emergency);
}

TEST(drivers_DriverSupervisor, ANodeResetByTheControllerIsRestartingUntilItsBootUpWhichClearsItsEmergency) {
  // A node latched by its setpoint watchdog (EMCY 0xFF02) stays in emergency until an NMT reset; the
  // controller's reset marks it restarting, and its boot-up (CiA 301: the error state reset) clears both.
  DriverSupervisor sup(two_nodes());
  sup.on_frame(heartbeat(3, 0), 0);
  sup.on_frame(heartbeat(4, 0), 0);
  sup.on_frame(encode(Emcy{4, emcy_code::kWatchdogExpired, error_register::kCommunication, kEmcyWholeNode, 0, 0}), 0);
  EXPECT_TRUE(sup.update(1).nodes[1].emergency);
  EXPECT_FALSE(sup.update(1).nodes[1].restarting);
  sup.expect_restart();
  EXPECT_TRUE(sup.update(2).nodes[1].restarting);
  EXPECT_TRUE(sup.update(2).nodes[1].emergency);
  sup.on_frame(heartbeat(4, 0, NodeState::kBootUp), 3);
  const auto& r = sup.update(4);
  EXPECT_FALSE(r.nodes[1].restarting);
  EXPECT_FALSE(r.nodes[1].emergency);
  // One still present after the boot-up is sent again, and counts.
  sup.on_frame(encode(Emcy{4, emcy_code::kOverTemperature, error_register::kTemperature, 0, 95, 0}), 5);
  EXPECT_TRUE(sup.update(6).nodes[1].emergency);
}

TEST(drivers_DriverSupervisor, BusOffUntilRestarted) {
  DriverSupervisor sup(two_nodes());
  BusEvent off;
  off.bus_off = true;
  sup.on_bus_event(off);
  EXPECT_TRUE(sup.report().bus_off);
  BusEvent restarted;
  restarted.restarted = true;
  sup.on_bus_event(restarted);
  EXPECT_FALSE(sup.report().bus_off);
}

TEST(drivers_DriverSupervisor, ErrorPassiveUntilBackToActive) {
  DriverSupervisor sup(two_nodes());
  BusEvent passive;
  passive.error_passive = true;
  sup.on_bus_event(passive);
  EXPECT_TRUE(sup.report().error_passive);
  BusEvent active;
  active.back_to_active = true;
  sup.on_bus_event(active);
  EXPECT_FALSE(sup.report().error_passive);
}

TEST(drivers_DriverSupervisor, BootUpAfterRequestedResetAsksForStart) {
  DriverSupervisor sup(two_nodes());
  sup.on_frame(heartbeat(4, 7), 0);
  sup.expect_restart();
  // The rebooted node starts its counter again at 0: accepted because boot-up resets the receiver.
  sup.on_frame(heartbeat(4, 0, NodeState::kBootUp), 1);
  EXPECT_EQ(sup.take_nodes_to_start(), 1U << 1);
  EXPECT_EQ(sup.take_nodes_to_start(), 0U);
  EXPECT_EQ(sup.report().e2e_rejected, 0U);
}

TEST(drivers_DriverSupervisor, UnexpectedBootUpIsReportedButNotStarted) {
  DriverSupervisor sup(two_nodes());
  sup.on_frame(heartbeat(3, 0, NodeState::kBootUp), 0);
  EXPECT_EQ(sup.take_nodes_to_start(), 0U);
  EXPECT_EQ(sup.report().nodes[0].state, static_cast<std::uint8_t>(NodeState::kBootUp));
}

TEST(drivers_DriverSupervisor, NodeStillPreOperationalAfterStartIsStartedAgainUntilOperational) {
  // A node that boots after the controller's NMT start reports pre-operational: ask again, on each of its
  // heartbeats, until it reports operational; from then on it is no longer being started.
  DriverSupervisor sup(two_nodes());
  sup.expect_start();
  sup.on_frame(heartbeat(3, 0, NodeState::kBootUp), 0);
  EXPECT_EQ(sup.take_nodes_to_start(), 1U << 0);
  sup.on_frame(heartbeat(3, 1, NodeState::kPreOperational), 1);
  EXPECT_EQ(sup.take_nodes_to_start(), 1U << 0);
  sup.on_frame(heartbeat(3, 2, NodeState::kOperational), 2);
  EXPECT_EQ(sup.take_nodes_to_start(), 0U);
  sup.on_frame(heartbeat(3, 3, NodeState::kPreOperational), 3);  // later, unasked: reported, not started
  EXPECT_EQ(sup.take_nodes_to_start(), 0U);
}

Frame stopped_heartbeat(std::uint8_t node, std::uint8_t counter, std::uint16_t flags) {
  return encode(Heartbeat{node, NodeState::kStopped, flags, counter});
}

TEST(drivers_DriverSupervisor, ANodeLatchedByALostControllerIsResetOnceAtStartThenStartedOnItsBootUp) {
  // A controller killed while tracking: its drivers' setpoint watchdog expired (error flags: watchdog
  // expired + de-energized, STOPPED; docs/can-protocol.md). The next controller's start asks for an NMT
  // reset of that node only, once, and its boot-up then asks for the start.
  DriverSupervisor sup(two_nodes());
  sup.expect_start();
  const std::uint16_t latched = error_flag::kWatchdogExpired | error_flag::kDeEnergized;
  sup.on_frame(stopped_heartbeat(4, 5, latched), 0);
  sup.on_frame(heartbeat(3, 0, NodeState::kPreOperational), 0);
  EXPECT_EQ(sup.take_nodes_to_reset(), 1U << 1);
  EXPECT_EQ(sup.take_nodes_to_start(), 1U << 0);
  sup.on_frame(stopped_heartbeat(4, 6, latched), 1);  // still latched, before the reset took: not again
  EXPECT_EQ(sup.take_nodes_to_reset(), 0U);
  sup.on_frame(heartbeat(4, 0, NodeState::kBootUp), 2);
  EXPECT_EQ(sup.take_nodes_to_start(), 1U << 1);
  EXPECT_EQ(sup.report().e2e_rejected, 0U);
}

TEST(drivers_DriverSupervisor, ALostControllerHeartbeatLatchIsResetAtStartToo) {
  DriverSupervisor sup(two_nodes());
  sup.expect_start();
  sup.on_frame(stopped_heartbeat(3, 1, error_flag::kControllerHeartbeatLost | error_flag::kDeEnergized), 0);
  EXPECT_EQ(sup.take_nodes_to_reset(), 1U << 0);
}

TEST(drivers_DriverSupervisor, ANodeStoppedForItsOwnFaultOrOutsideAStartIsNotReset) {
  DriverSupervisor sup(two_nodes());
  sup.expect_start();
  // Over-temperature: a fault of the driver, the operator's to judge.
  sup.on_frame(stopped_heartbeat(3, 1, error_flag::kOverTemperature | error_flag::kDeEnergized), 0);
  // Stopped without a latch (a clean NMT stop): the NMT start brings it back; no reset.
  sup.on_frame(stopped_heartbeat(4, 1, 0), 0);
  EXPECT_EQ(sup.take_nodes_to_reset(), 0U);
  // Once running (no start pending), a node latched by a lost controller is the supervisor's fault, not
  // reset behind the operator's back.
  sup.on_frame(heartbeat(3, 2), 1);
  sup.on_frame(heartbeat(4, 2), 1);
  sup.on_frame(stopped_heartbeat(4, 3, error_flag::kWatchdogExpired | error_flag::kDeEnergized), 2);
  EXPECT_EQ(sup.take_nodes_to_reset(), 0U);
}

TEST(drivers_DriverSupervisor, TheSafeStateEndsAPendingReset) {
  DriverSupervisor sup(two_nodes());
  sup.expect_start();
  sup.on_frame(stopped_heartbeat(3, 1, error_flag::kWatchdogExpired), 0);
  sup.cancel_start();
  EXPECT_EQ(sup.take_nodes_to_reset(), 0U);
}

TEST(drivers_DriverSupervisor, ArmingNeedsEveryNodeOperationalSinceItsStartOrReset) {
  // Heartbeats within the timeout are not enough: a node that does not apply setpoints (pre-operational,
  // or not yet rebooted after an NMT reset) must keep the link from reading healthy.
  DriverSupervisor sup(two_nodes());
  sup.on_frame(heartbeat(3, 0, NodeState::kPreOperational), 0);
  sup.on_frame(heartbeat(4, 0), 0);
  EXPECT_FALSE(sup.update(1).nodes[0].operational);
  EXPECT_TRUE(sup.update(1).nodes[1].operational);
  EXPECT_FALSE(sup.update(1).all_healthy());
  sup.on_frame(heartbeat(3, 1), 2);
  EXPECT_TRUE(sup.update(3).all_healthy());
  // The operator's reset restarts every node: the heartbeats from before it still say operational, but
  // the link is not healthy until each node has said so again.
  sup.expect_restart();
  sup.expect_start();
  EXPECT_FALSE(sup.update(4).all_healthy());
  sup.on_frame(heartbeat(3, 0, NodeState::kBootUp), 5);
  sup.on_frame(heartbeat(4, 0, NodeState::kBootUp), 5);
  sup.on_frame(heartbeat(3, 1), 6);
  EXPECT_FALSE(sup.update(7).all_healthy());
  sup.on_frame(heartbeat(4, 1), 8);
  EXPECT_TRUE(sup.update(9).all_healthy());
}

TEST(drivers_DriverSupervisor, OperationalNodeThatLeavesOperationalIsAliveButNotOperational) {
  // Unasked, a node drops to pre-operational (its own error behaviour), to stopped (another master's NMT)
  // or reboots (boot-up): its heartbeat stays fresh, so the report must keep the two apart for the loop to
  // latch the right fault (driver-not-operational, not driver-heartbeat).
  const NodeState left[] = {NodeState::kPreOperational, NodeState::kStopped, NodeState::kBootUp};
  for (const NodeState s : left) {
    DriverSupervisor sup(two_nodes());
    sup.on_frame(heartbeat(3, 0), 0);
    sup.on_frame(heartbeat(4, 0), 0);
    ASSERT_TRUE(sup.update(1).all_healthy());
    sup.on_frame(heartbeat(3, 1, s), 2);
    const hal::DriverReport& r = sup.update(3);
    EXPECT_TRUE(r.nodes[0].heartbeat_ok) << static_cast<int>(s);
    EXPECT_FALSE(r.nodes[0].operational) << static_cast<int>(s);
    EXPECT_TRUE(r.nodes[1].operational) << static_cast<int>(s);
    EXPECT_FALSE(r.all_healthy()) << static_cast<int>(s);
  }
}

TEST(drivers_DriverSupervisor, SafeStateEndsStartUp) {
  DriverSupervisor sup(two_nodes());
  sup.expect_start();
  sup.cancel_start();
  sup.on_frame(heartbeat(3, 0, NodeState::kPreOperational), 0);
  EXPECT_EQ(sup.take_nodes_to_start(), 0U);
}

}  // namespace
}  // namespace ema::drivers::can
