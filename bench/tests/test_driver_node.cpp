// The emulated driver node against the driver-side rules of docs/can-protocol.md. Expected values come
// from the protocol (periods, watchdog cycles, counters) and from the first-order coil model.
#include "bench/driver_node.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using namespace ema::drivers::can;
using ema::bench::DriverNode;
using ema::bench::NodeConfig;

constexpr std::int64_t kMs = 1'000'000;

// Node 1 drives coils 0 and 1 (both in setpoint group 1) on channels 0 and 1; L = 1 mH, R = 1 ohm gives
// tau = L/R = 1 ms; limit 5 A.
NodeConfig two_coil_node() {
  NodeConfig c;
  c.node_id = 1;
  c.channels = {{0, 0, 1e-3, 1.0, 5.0}, {1, 1, 1e-3, 1.0, 5.0}};
  c.watchdog_cycles = 3;
  return c;
}

struct Bus {
  std::uint8_t counter = 0;
  Frame setpoint(double i0_a, double i1_a) const {
    SetpointGroup g;
    g.group = 1;
    g.current_counts[0] = current_to_counts(i0_a, 0.01);
    g.current_counts[1] = current_to_counts(i1_a, 0.01);
    g.counter = counter;
    return encode(g);
  }
  Frame sync() const { return encode(Sync{counter}); }
  // One controller cycle: the setpoint frame, then the SYNC, then the counter advances.
  void cycle(DriverNode& n, std::int64_t t, double i0_a, double i1_a) {
    n.on_frame(setpoint(i0_a, i1_a), t);
    n.on_frame(sync(), t);
    counter = e2e_next_counter(counter);
  }
};

int count_emcy(const std::vector<Frame>& frames, std::uint16_t code) {
  int n = 0;
  for (const Frame& f : frames) {
    const auto d = decode_emcy(f);
    if (d.ok() && d.message.error_code == code) ++n;
  }
  return n;
}

DriverNode started_node(std::int64_t t = 0) {
  DriverNode n(two_coil_node());
  n.power_on(t);
  n.on_frame(encode(Nmt{NmtCommand::kStart, 0}), t);
  return n;
}

TEST(bench_DriverNode, PowerOnSendsBootUpHeartbeatAndWaitsPreOperational) {
  DriverNode n(two_coil_node());
  n.power_on(0);
  const auto out = n.take_outbox();
  ASSERT_EQ(out.size(), 1U);
  const auto hb = decode_heartbeat(out[0]);
  ASSERT_TRUE(hb.ok());
  EXPECT_EQ(hb.message.state, NodeState::kBootUp);
  EXPECT_EQ(n.state(), NodeState::kPreOperational);
}

TEST(bench_DriverNode, SetpointsBeforeNmtStartAreNotApplied) {
  DriverNode n(two_coil_node());
  n.power_on(0);
  Bus b;
  b.cycle(n, kMs, 1.0, -1.0);
  EXPECT_EQ(n.target_a(0), 0.0);
  EXPECT_EQ(n.counters().syncs_applied, 0U);
}

TEST(bench_DriverNode, SyncAppliesTheSetpointAndCurrentFollowsFirstOrder) {
  DriverNode n = started_node();
  Bus b;
  b.cycle(n, 0, 2.0, -1.0);
  EXPECT_DOUBLE_EQ(n.target_a(0), 2.0);
  EXPECT_DOUBLE_EQ(n.target_a(1), -1.0);
  n.tick(kMs);  // one time constant: i = i_target (1 - e^-1)
  EXPECT_NEAR(n.current_a(0), 2.0 * (1.0 - std::exp(-1.0)), 1e-12);
  EXPECT_NEAR(n.current_a(1), -1.0 * (1.0 - std::exp(-1.0)), 1e-12);
}

TEST(bench_DriverNode, SetpointWithoutItsSyncChangesNothing) {
  DriverNode n = started_node();
  n.on_frame(Bus{}.setpoint(2.0, 2.0), 0);
  EXPECT_EQ(n.target_a(0), 0.0);
}

TEST(bench_DriverNode, SyncWithAnotherCounterKeepsThePreviousCurrents) {
  DriverNode n = started_node();
  Bus b;
  b.cycle(n, 0, 1.0, 1.0);
  n.on_frame(b.setpoint(3.0, 3.0), kMs);
  n.on_frame(encode(Sync{static_cast<std::uint8_t>(b.counter + 1)}), kMs);
  EXPECT_DOUBLE_EQ(n.target_a(0), 1.0);
  EXPECT_EQ(n.counters().syncs_skipped, 1U);
}

TEST(bench_DriverNode, CorruptedSetpointIsRejectedAsWrongCrcAndNotApplied) {
  DriverNode n = started_node();
  Bus b;
  b.cycle(n, 0, 1.0, 1.0);
  Frame bad = b.setpoint(4.0, 4.0);
  bad.data[0] ^= 0x01;  // one bit: CRC-8 detects every single-bit error
  n.on_frame(bad, kMs);
  n.on_frame(b.sync(), kMs);
  EXPECT_EQ(n.counters().e2e_wrong_crc, 1U);
  EXPECT_DOUBLE_EQ(n.target_a(0), 1.0);
}

TEST(bench_DriverNode, RepeatedSetpointIsCountedAndTheOriginalStillApplies) {
  DriverNode n = started_node();
  Bus b;
  const Frame f = b.setpoint(1.5, 0.5);
  n.on_frame(f, 0);
  n.on_frame(f, 0);  // same counter again: REPEATED
  n.on_frame(b.sync(), 0);
  EXPECT_EQ(n.counters().e2e_repeated, 1U);
  EXPECT_DOUBLE_EQ(n.target_a(0), 1.5);
}

TEST(bench_DriverNode, ACorruptedCopyAfterTheValidFrameNeitherBlocksNorAltersTheCycle) {
  // docs/can-protocol.md, SYNC rule: the newest frame that passed its E2E check is kept; a copy that fails
  // it (here corrupted in the wire, or forged) is counted and changes nothing.
  DriverNode n = started_node();
  Bus b;
  n.on_frame(b.setpoint(1.5, 0.5), 0);
  Frame bad = b.setpoint(4.0, 4.0);
  bad.data[0] ^= 0x01;
  n.on_frame(bad, 0);
  n.on_frame(b.sync(), 0);
  EXPECT_EQ(n.counters().e2e_wrong_crc, 1U);
  EXPECT_EQ(n.counters().syncs_applied, 1U);
  EXPECT_DOUBLE_EQ(n.target_a(0), 1.5);
  EXPECT_DOUBLE_EQ(n.target_a(1), 0.5);
}

TEST(bench_DriverNode, ACycleWhoseOnlyFrameFailsItsCheckIsNotApplied) {
  DriverNode n = started_node();
  Bus b;
  b.cycle(n, 0, 1.0, 1.0);
  Frame bad = b.setpoint(4.0, 4.0);
  bad.data[7] ^= 0xFF;  // the CRC byte itself
  n.on_frame(bad, kMs);
  n.on_frame(b.sync(), kMs);
  EXPECT_EQ(n.counters().syncs_skipped, 1U);
  EXPECT_DOUBLE_EQ(n.target_a(0), 1.0);
}

TEST(bench_DriverNode, CorruptedAndRepeatedControllerHeartbeatsAreCounted) {
  DriverNode n = started_node();
  Heartbeat h;
  h.node_id = 0x7F;
  h.state = NodeState::kOperational;
  const Frame good = encode(h);
  Frame bad = good;
  bad.data[1] ^= 0x04;
  n.on_frame(good, 0);
  n.on_frame(good, 0);  // same counter: REPEATED
  n.on_frame(bad, 0);   // WRONGCRC
  EXPECT_EQ(n.counters().e2e_repeated, 1U);
  EXPECT_EQ(n.counters().e2e_wrong_crc, 1U);
}

TEST(bench_DriverNode, SetpointAboveTheCurrentLimitIsReducedToTheLimit) {
  DriverNode n = started_node();
  Bus b;
  b.cycle(n, 0, 8.0, -8.0);  // limit 5 A
  EXPECT_DOUBLE_EQ(n.target_a(0), 5.0);
  EXPECT_DOUBLE_EQ(n.target_a(1), -5.0);
  EXPECT_EQ(n.counters().currents_limited, 2U);
}

TEST(bench_DriverNode, WatchdogExpiresAfterItsCyclesDeEnergizesAndLatches) {
  DriverNode n = started_node();
  Bus b;
  b.cycle(n, 0, 2.0, 2.0);
  n.take_outbox();
  // 3 cycles of 1 ms without a valid setpoint are tolerated; the first tick beyond 3 ms expires.
  n.tick(3 * kMs);
  EXPECT_EQ(n.state(), NodeState::kOperational);
  n.tick(3 * kMs + 1);
  EXPECT_EQ(n.state(), NodeState::kStopped);
  EXPECT_TRUE(n.latched());
  EXPECT_EQ(n.target_a(0), 0.0);
  EXPECT_TRUE(n.error_flags() & error_flag::kWatchdogExpired);
  EXPECT_TRUE(n.error_flags() & error_flag::kDeEnergized);
  EXPECT_EQ(count_emcy(n.take_outbox(), emcy_code::kWatchdogExpired), 1);
  // Latched: NMT start does not restart it, setpoints are ignored.
  n.on_frame(encode(Nmt{NmtCommand::kStart, 0}), 4 * kMs);
  b.cycle(n, 4 * kMs, 1.0, 1.0);
  EXPECT_EQ(n.state(), NodeState::kStopped);
  EXPECT_EQ(n.target_a(0), 0.0);
}

TEST(bench_DriverNode, OwnStallIsForgivenToTheWatchdogOnce) {
  // The emulator's last tick is at 0, its next at 100 ms (its process descheduled in between): the bench
  // forgives the lateness, 100 - 0 - 1 = 99 ms (bench/main.cpp), at 100 ms.
  constexpr std::int64_t kNext = 100 * kMs;
  constexpr std::int64_t kLate = kNext - 0 - kMs;
  {
    // A setpoint applied before the stall: its reference moves by 99 ms, to 99 ms, so the watchdog
    // (3 cycles of 1 ms) expires after 102 ms, not at once.
    DriverNode n = started_node();
    Bus b;
    b.cycle(n, 0, 2.0, 2.0);
    n.forgive(kLate, kNext);
    n.tick(kNext + 2 * kMs);
    EXPECT_EQ(n.state(), NodeState::kOperational);
    n.tick(kNext + 2 * kMs + 1);
    EXPECT_EQ(n.state(), NodeState::kStopped);
  }
  {
    // The last setpoint and SYNC waited in the queue during the stall and are applied at its end: that
    // reference is already after the stall, and shifting it as well would hold the coils 99 ms longer.
    DriverNode n = started_node();
    Bus b;
    b.cycle(n, 0, 2.0, 2.0);
    b.cycle(n, kNext, 2.0, 2.0);
    n.forgive(kLate, kNext);
    n.tick(kNext + 3 * kMs);
    EXPECT_EQ(n.state(), NodeState::kOperational);
    n.tick(kNext + 3 * kMs + 1);
    EXPECT_EQ(n.state(), NodeState::kStopped);
  }
}

TEST(bench_DriverNode, WatchdogIsArmedByTheFirstAppliedSetpoint) {
  DriverNode n = started_node();
  n.tick(100 * kMs);  // no setpoint yet: outputs at zero, nothing to guard
  EXPECT_EQ(n.state(), NodeState::kOperational);
  Bus b;
  b.cycle(n, 100 * kMs, 1.0, 1.0);
  n.tick(103 * kMs + 1);  // armed now: 3 cycles later it expires
  EXPECT_TRUE(n.latched());
}

TEST(bench_DriverNode, NmtResetClearsTheLatchAndStartResumes) {
  DriverNode n = started_node();
  Bus{}.cycle(n, 0, 1.0, 1.0);
  n.tick(10 * kMs);
  ASSERT_TRUE(n.latched());
  n.take_outbox();
  n.on_frame(encode(Nmt{NmtCommand::kResetNode, 1}), 11 * kMs);
  const auto out = n.take_outbox();
  ASSERT_FALSE(out.empty());
  EXPECT_EQ(decode_heartbeat(out[0]).message.state, NodeState::kBootUp);
  EXPECT_EQ(count_emcy(out, emcy_code::kNoError), 1);  // the emergency is reset
  EXPECT_FALSE(n.latched());
  n.on_frame(encode(Nmt{NmtCommand::kStart, 0}), 11 * kMs);
  Bus b;
  b.cycle(n, 11 * kMs, 1.0, 1.0);
  EXPECT_EQ(n.state(), NodeState::kOperational);
  EXPECT_DOUBLE_EQ(n.target_a(0), 1.0);
}

TEST(bench_DriverNode, NmtForAnotherNodeIsIgnored) {
  DriverNode n = started_node();
  n.on_frame(encode(Nmt{NmtCommand::kStop, 2}), 0);
  EXPECT_EQ(n.state(), NodeState::kOperational);
}

TEST(bench_DriverNode, HeartbeatsComeAtTheirPeriodAndStatusPerChannel) {
  DriverNode n(two_coil_node());
  n.power_on(0);
  n.take_outbox();
  // 1 s in 1 ms ticks: heartbeat every 100 ms -> 10; status every 20 ms per channel -> 50 x 2 channels.
  for (int k = 1; k <= 1000; ++k) n.tick(k * kMs);
  int hb = 0, st = 0;
  for (const Frame& f : n.take_outbox()) {
    if (decode_heartbeat(f).ok()) ++hb;
    if (decode_status(f).ok()) ++st;
  }
  EXPECT_EQ(hb, 10);
  EXPECT_EQ(st, 100);
}

/// A node with these faults, started and driven at 1 A for the cycles at 0..4 ms (a tick after each).
DriverNode driven_for_5_ms(const ema::bench::NodeFaults& f, Bus& b) {
  DriverNode n(two_coil_node(), f);
  n.power_on(0);
  n.on_frame(encode(Nmt{NmtCommand::kStart, 0}), 0);
  for (int k = 0; k < 5; ++k) {
    b.cycle(n, k * kMs, 1.0, 1.0);
    n.tick(k * kMs);
  }
  return n;
}

TEST(bench_DriverNode, OverTemperatureAtItsTimeSendsEmcyAndDeEnergizes) {
  ema::bench::NodeFaults f;
  f.over_temperature = {{5 * kMs, ema::bench::kNeverNs}};
  Bus b;
  DriverNode n = driven_for_5_ms(f, b);
  EXPECT_EQ(count_emcy(n.take_outbox(), emcy_code::kOverTemperature), 0);
  b.cycle(n, 5 * kMs, 1.0, 1.0);
  n.tick(5 * kMs);
  EXPECT_EQ(count_emcy(n.take_outbox(), emcy_code::kOverTemperature), 1);
  EXPECT_EQ(n.target_a(0), 0.0);
  EXPECT_TRUE(n.error_flags() & error_flag::kOverTemperature);
}

TEST(bench_DriverNode, DropToPreOperationalAtItsTimeTurnsTheOutputsOffWithoutEmcy) {
  ema::bench::NodeFaults f;
  f.pre_operational = {{5 * kMs, ema::bench::kNeverNs}};
  Bus b;
  DriverNode n = driven_for_5_ms(f, b);
  EXPECT_EQ(n.state(), NodeState::kOperational);
  EXPECT_DOUBLE_EQ(n.target_a(0), 1.0);
  n.tick(5 * kMs);
  EXPECT_EQ(n.state(), NodeState::kPreOperational);
  EXPECT_EQ(n.target_a(0), 0.0);
  // Pre-operational applies no setpoints; its heartbeats say so (0x7F), and nothing is an emergency.
  b.cycle(n, 6 * kMs, 1.0, 1.0);
  EXPECT_EQ(n.target_a(0), 0.0);
  for (int k = 7; k <= 200; ++k) n.tick(k * kMs);
  int hb_preop = 0;
  for (const Frame& fr : n.take_outbox()) {
    EXPECT_FALSE(decode_emcy(fr).ok());
    const auto h = decode_heartbeat(fr);
    if (h.ok() && h.message.state == NodeState::kPreOperational) ++hb_preop;
  }
  EXPECT_GE(hb_preop, 1);
  // Started again by the controller (after an operator reset), it stays operational: the drop happens once.
  n.on_frame(encode(Nmt{NmtCommand::kStart, 0}), 201 * kMs);
  n.tick(202 * kMs);
  EXPECT_EQ(n.state(), NodeState::kOperational);
}

TEST(bench_DriverNode, OverTemperatureOverAtItsSpansEndAndResetRunsAgainUntilTheNextSpan) {
  ema::bench::NodeFaults f;
  f.over_temperature = {{5 * kMs, 10 * kMs}, {30 * kMs, 40 * kMs}};
  Bus b;
  DriverNode n = driven_for_5_ms(f, b);
  n.tick(5 * kMs);
  EXPECT_EQ(n.state(), NodeState::kStopped);
  n.tick(10 * kMs);  // cooled down; still latched until a reset
  EXPECT_TRUE(n.latched());
  n.on_frame(encode(Nmt{NmtCommand::kResetNode, 0}), 11 * kMs);
  n.on_frame(encode(Nmt{NmtCommand::kStart, 0}), 12 * kMs);
  EXPECT_EQ(n.state(), NodeState::kOperational);
  EXPECT_FALSE(n.error_flags() & error_flag::kOverTemperature);
  n.take_outbox();
  n.tick(30 * kMs);  // the second span: one more emergency
  EXPECT_EQ(count_emcy(n.take_outbox(), emcy_code::kOverTemperature), 1);
  EXPECT_EQ(n.state(), NodeState::kStopped);
}

TEST(bench_DriverNode, DropToPreOperationalOnceInEachSpan) {
  ema::bench::NodeFaults f;
  f.pre_operational = {{5 * kMs, 20 * kMs}, {50 * kMs, 60 * kMs}};
  Bus b;
  DriverNode n = driven_for_5_ms(f, b);
  n.tick(5 * kMs);
  EXPECT_EQ(n.state(), NodeState::kPreOperational);
  n.on_frame(encode(Nmt{NmtCommand::kStart, 0}), 10 * kMs);  // started again within the first span
  n.tick(11 * kMs);
  EXPECT_EQ(n.state(), NodeState::kOperational);
  n.tick(49 * kMs);
  EXPECT_EQ(n.state(), NodeState::kOperational);
  n.tick(50 * kMs);  // the second span
  EXPECT_EQ(n.state(), NodeState::kPreOperational);
}

TEST(bench_DriverNode, HeartbeatStopsInItsSpanAndResumes) {
  ema::bench::NodeFaults f;
  f.heartbeat_stop = {{150 * kMs, 450 * kMs}};
  DriverNode n(two_coil_node(), f);
  n.power_on(0);
  n.take_outbox();
  for (int k = 1; k <= 1000; ++k) n.tick(k * kMs);
  int hb = 0;
  for (const Frame& fr : n.take_outbox())
    if (decode_heartbeat(fr).ok()) ++hb;
  EXPECT_EQ(hb, 7);  // every 100 ms from 100 ms to 1000 ms but 200, 300 and 400 ms
}

TEST(bench_DriverNode, HeartbeatStopsAtItsTimeWhileStatusContinues) {
  ema::bench::NodeFaults f;
  f.heartbeat_stop = {{250 * kMs, ema::bench::kNeverNs}};
  DriverNode n(two_coil_node(), f);
  n.power_on(0);
  n.take_outbox();
  for (int k = 1; k <= 1000; ++k) n.tick(k * kMs);
  int hb = 0, st = 0;
  for (const Frame& fr : n.take_outbox()) {
    if (decode_heartbeat(fr).ok()) ++hb;
    if (decode_status(fr).ok()) ++st;
  }
  EXPECT_EQ(hb, 2);  // 100 ms and 200 ms
  EXPECT_EQ(st, 100);
}

TEST(bench_DriverNode, LostControllerHeartbeatDeEnergizes) {
  NodeConfig c = two_coil_node();
  c.watchdog_cycles = 100;  // keep the setpoint watchdog out of the way
  DriverNode n(c);
  n.power_on(0);
  n.on_frame(encode(Nmt{NmtCommand::kStart, 0}), 0);
  Bus b;
  // Setpoints keep coming every 1 ms but the controller heartbeat never does: timeout 300 ms.
  for (int k = 0; k <= 301; ++k) {
    b.cycle(n, k * kMs, 0.5, 0.5);
    n.tick(k * kMs);
  }
  EXPECT_TRUE(n.latched());
  EXPECT_EQ(count_emcy(n.take_outbox(), emcy_code::kControllerHeartbeatLost), 1);
}

TEST(bench_DriverNode, ADeadControllerTripsTheWatchdogFirstAndNoSecondEmcy) {
  // docs/can-protocol.md, precedence: both the setpoints and the heartbeat stop. The setpoint watchdog
  // (3 cycles of 1 ms) expires long before the heartbeat timeout (3 x 100 ms) and latches the node
  // STOPPED; a stopped node no longer supervises the controller, so no 0x8130 and no flag bit 6 follow.
  DriverNode n = started_node();
  Bus b;
  Heartbeat h;
  h.node_id = 0x7F;
  h.state = NodeState::kOperational;
  n.on_frame(encode(h), 0);
  b.cycle(n, 0, 0.5, 0.5);
  for (int k = 0; k <= 500; ++k) n.tick(k * kMs);  // 500 ms of silence
  const auto out = n.take_outbox();
  EXPECT_TRUE(n.latched());
  EXPECT_EQ(count_emcy(out, emcy_code::kWatchdogExpired), 1);
  EXPECT_EQ(count_emcy(out, emcy_code::kControllerHeartbeatLost), 0);
  std::uint16_t flags = 0;
  for (const Frame& f : out) {
    const auto hb = decode_heartbeat(f);
    if (hb.ok()) flags = hb.message.error_flags;
  }
  EXPECT_NE(flags & error_flag::kWatchdogExpired, 0);
  EXPECT_EQ(flags & error_flag::kControllerHeartbeatLost, 0);
}

TEST(bench_DriverNode, StatusReportsTheMeasuredCurrent) {
  DriverNode n = started_node();
  Bus b;
  b.cycle(n, 0, 2.0, 0.0);
  n.take_outbox();
  n.tick(20 * kMs);  // 20 tau: current has settled at 2 A = 200 counts
  int seen = 0;
  for (const Frame& f : n.take_outbox()) {
    const auto s = decode_status(f);
    if (!s.ok() || s.message.channel != 0) continue;
    EXPECT_EQ(s.message.current_counts, 200);
    ++seen;
  }
  EXPECT_EQ(seen, 1);
}

}  // namespace
