// The SocketCAN socket and CanCoilBus on a real vcan0 (run through scripts/vcan-run, as root inside
// User-Mode Linux when the host kernel has no CAN).
#include "drivers/can/can_coil_bus.hpp"
#include "drivers/can/socketcan.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <ctime>
#include <string>
#include <thread>

namespace ema::drivers::can {
namespace {

constexpr const char* kIf = "vcan0";
constexpr std::int64_t kMs = 1'000'000;

CanSocket open_or_die(const CanSocketOptions& o) {
  auto r = CanSocket::open(o);
  if (!r.socket) {
    ADD_FAILURE() << r.error;
    std::abort();
  }
  return std::move(*r.socket);
}

CanSocketOptions options(bool fd = false) {
  CanSocketOptions o;
  o.interface_name = kIf;
  o.fd = fd;
  return o;
}

// Waits up to 1 s for one data frame.
bool receive_frame(CanSocket& s, Received& out) {
  for (int i = 0; i < 1000; ++i) {
    const RecvStatus st = s.receive(out);
    if (st == RecvStatus::kFrame) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

bool ip(const std::string& args) { return std::system(("ip link set " + std::string(kIf) + " " + args).c_str()) == 0; }

std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

CanLinkConfig link_config() {
  CanLinkConfig c;
  c.interface_name = kIf;
  c.node_ids = {1, 2};
  c.coils = {{1, 0}, {1, 1}, {2, 0}, {2, 1}};
  return c;
}

TEST(drivers_SocketCan, MissingInterfaceIsNamedInTheError) {
  CanSocketOptions o = options();
  o.interface_name = "vcan9";
  const auto r = CanSocket::open(o);
  EXPECT_FALSE(r.socket.has_value());
  EXPECT_NE(r.error.find("'vcan9' does not exist"), std::string::npos) << r.error;
}

TEST(drivers_SocketCan, OpensAndClosesWithoutLeakingDescriptors) {
  int first = -1;
  for (int i = 0; i < 200; ++i) {
    CanSocket s = open_or_die(options());
    if (i == 0) first = s.native_handle();
    EXPECT_EQ(s.native_handle(), first);  // the same descriptor number comes back every time
  }
}

TEST(drivers_SocketCan, ReceiveBufferIsReadBackFromTheKernel) {
  // The kernel doubles the requested SO_RCVBUF for its bookkeeping; as root SO_RCVBUFFORCE is not
  // clamped by rmem_max, unprivileged it is.
  CanSocketOptions o = options();
  o.rx_buffer_bytes = 1 << 20;
  CanSocket s = open_or_die(o);
  EXPECT_GT(s.rx_buffer_bytes(), 0);
  if (geteuid() == 0) {
    EXPECT_EQ(s.rx_buffer_bytes(), 2 << 20);
  }
}

TEST(drivers_SocketCan, FrameSentOnOneSocketArrivesOnAnotherWithAKernelTimestamp) {
  CanSocket rx = open_or_die(options());
  CanSocket tx = open_or_die(options());
  const Frame sent = encode(Status{2, 1, -300, 35, 0, 190, 4});
  const std::int64_t before = realtime_ns();
  ASSERT_EQ(tx.send(sent), SendStatus::kOk);
  Received got;
  ASSERT_TRUE(receive_frame(rx, got));
  EXPECT_EQ(got.frame.id, sent.id);
  EXPECT_EQ(got.frame.len, sent.len);
  EXPECT_EQ(got.frame.data, sent.data);
  EXPECT_GE(got.kernel_timestamp_ns, before - 1000 * kMs);
  EXPECT_LE(got.kernel_timestamp_ns, realtime_ns() + 1000 * kMs);
  EXPECT_TRUE(decode_status(got.frame).ok());
}

TEST(drivers_SocketCan, FiltersDeliverOnlyTheConfiguredIdentifiers) {
  CanSocketOptions o = options();
  o.filters = {{heartbeat_id(1), 0x7FF}};
  CanSocket rx = open_or_die(o);
  CanSocket tx = open_or_die(options());
  ASSERT_EQ(tx.send(encode(Heartbeat{2, NodeState::kOperational, 0, 0})), SendStatus::kOk);
  ASSERT_EQ(tx.send(encode(Heartbeat{1, NodeState::kOperational, 0, 0})), SendStatus::kOk);
  Received got;
  ASSERT_TRUE(receive_frame(rx, got));
  EXPECT_EQ(got.frame.id, heartbeat_id(1));
  EXPECT_EQ(rx.receive(got), RecvStatus::kEmpty);
}

TEST(drivers_SocketCan, ReceiveNeverBlocksOnAnEmptySocket) {
  CanSocket rx = open_or_die(options());
  Received got;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(rx.receive(got), RecvStatus::kEmpty);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(50));
}

TEST(drivers_SocketCan, CanFdFrameRoundTrips) {
  // vcan has the CAN FD MTU (72) by default.
  CanSocket rx = open_or_die(options(true));
  CanSocket tx = open_or_die(options(true));
  SetpointFd m;
  m.current_counts[15] = -2047;
  ASSERT_EQ(tx.send(encode(m)), SendStatus::kOk);
  Received got;
  ASSERT_TRUE(receive_frame(rx, got));
  EXPECT_TRUE(got.frame.fd);
  const auto d = decode_setpoint_fd(got.frame);
  ASSERT_TRUE(d.ok()) << to_string(d.error);
  EXPECT_EQ(d.message.current_counts[15], -2047);
}

TEST(drivers_SocketCan, CanFdOnAClassicOnlyInterfaceIsRefused) {
  ASSERT_TRUE(ip("down") && ip("mtu 16") && ip("up"));
  const auto r = CanSocket::open(options(true));
  EXPECT_TRUE(ip("down") && ip("mtu 72") && ip("up"));
  EXPECT_FALSE(r.socket.has_value());
  EXPECT_NE(r.error.find("'vcan0' is not CAN FD capable"), std::string::npos) << r.error;
}

TEST(drivers_SocketCan, BurstOfWritesNeverBlocksAndEveryFrameIsAccounted) {
  // vcan has no queue (qdisc noqueue, its xmit never reports busy), so ENOBUFS cannot be provoked on
  // it; what can be checked is that a burst never blocks and that every write is either sent or
  // counted as queue-full.
  CanSocket tx = open_or_die(options());
  const Frame f = encode(Sync{1});
  const auto t0 = std::chrono::steady_clock::now();
  constexpr int kBurst = 20000;
  for (int i = 0; i < kBurst; ++i) tx.send(f);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  EXPECT_EQ(tx.counters().tx_frames + tx.counters().tx_queue_full, static_cast<std::uint64_t>(kBurst));
}

TEST(drivers_SocketCan, InterfaceDownMidRunIsReportedAndRecovers) {
  CanSocket tx = open_or_die(options());
  ASSERT_TRUE(ip("down"));
  const SendStatus while_down = tx.send(encode(Sync{0}));
  const bool up_while_down = tx.interface_up();
  ASSERT_TRUE(ip("up"));
  EXPECT_EQ(while_down, SendStatus::kInterfaceDown);
  EXPECT_FALSE(up_while_down);
  EXPECT_EQ(tx.send(encode(Sync{0})), SendStatus::kOk);
}

TEST(drivers_SocketCan, InterfaceNotUpAtOpenIsRefused) {
  ASSERT_TRUE(ip("down"));
  const auto r = CanSocket::open(options());
  ASSERT_TRUE(ip("up"));
  EXPECT_NE(r.error.find("'vcan0' is down"), std::string::npos) << r.error;
}

// ---- CanCoilBus against a node played by a raw socket --------------------------------------------

TEST(drivers_CanCoilBus, StartupSendsNmtStartToAllNodes) {
  CanSocket node = open_or_die(options());
  auto created = CanCoilBus::create(link_config());
  ASSERT_TRUE(created.bus) << created.error;
  Received got;
  ASSERT_TRUE(receive_frame(node, got));
  const auto nmt = decode_nmt(got.frame);
  ASSERT_TRUE(nmt.ok());
  EXPECT_EQ(nmt.message.command, NmtCommand::kStart);
  EXPECT_EQ(nmt.message.node_id, kNmtAllNodes);
}

TEST(drivers_CanCoilBus, WriteCurrentsSendsSetpointsThenSync) {
  auto created = CanCoilBus::create(link_config());
  ASSERT_TRUE(created.bus) << created.error;
  CanSocket node = open_or_die(options());  // opened after the NMT start
  control::CoilVector i(4);
  i << 1.0, -2.5, 0.0, 20.0;  // 100, -250, 0, 2000 counts at 0.01 A
  ASSERT_EQ(created.bus->write_currents(i), hal::WriteResult::kOk);
  Received got;
  ASSERT_TRUE(receive_frame(node, got));
  const auto sp = decode_setpoint_group(got.frame);
  ASSERT_TRUE(sp.ok()) << to_string(sp.error);
  EXPECT_EQ(sp.message.current_counts, (std::array<std::int16_t, 4>{100, -250, 0, 2000}));
  ASSERT_TRUE(receive_frame(node, got));
  EXPECT_EQ(decode_sync(got.frame).message.counter, sp.message.counter);
}

TEST(drivers_CanCoilBus, PollTracksHeartbeatsStatusAndRejections) {
  auto created = CanCoilBus::create(link_config());
  ASSERT_TRUE(created.bus) << created.error;
  CanCoilBus& bus = *created.bus;
  CanSocket node = open_or_die(options());
  ASSERT_EQ(node.send(encode(Heartbeat{1, NodeState::kOperational, 0, 0})), SendStatus::kOk);
  ASSERT_EQ(node.send(encode(Heartbeat{2, NodeState::kOperational, 0, 0})), SendStatus::kOk);
  ASSERT_EQ(node.send(encode(Status{2, 1, 1999, 40, 0, 192, 0})), SendStatus::kOk);
  Frame bad = encode(Status{1, 0, 5, 40, 0, 192, 0});
  bad.data[0] ^= 0x10;
  ASSERT_EQ(node.send(bad), SendStatus::kOk);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const hal::DriverReport& r = bus.poll(1000 * kMs);
  EXPECT_TRUE(r.all_healthy());
  EXPECT_EQ(r.e2e_rejected, 1U);
  EXPECT_DOUBLE_EQ(bus.supervisor().channel(1, 1).current_a, 19.99);
  EXPECT_FALSE(bus.supervisor().channel(0, 0).valid);
  // No heartbeat for more than 3 x 100 ms.
  EXPECT_FALSE(bus.poll(1301 * kMs + 1).all_healthy());
}

TEST(drivers_CanCoilBus, PollSendsTheControllerHeartbeatAtItsPeriod) {
  auto created = CanCoilBus::create(link_config());
  ASSERT_TRUE(created.bus) << created.error;
  CanSocketOptions o = options();
  o.filters = {{heartbeat_id(0x7F), 0x7FF}};
  CanSocket node = open_or_die(o);
  CanCoilBus& bus = *created.bus;
  bus.poll(0);
  bus.poll(50 * kMs);   // not due
  bus.poll(100 * kMs);  // due
  Received got;
  ASSERT_TRUE(receive_frame(node, got));
  const auto hb = decode_heartbeat(got.frame);
  ASSERT_TRUE(hb.ok());
  EXPECT_EQ(hb.message.counter, 0);
  ASSERT_TRUE(receive_frame(node, got));
  EXPECT_EQ(decode_heartbeat(got.frame).message.counter, 1);
  EXPECT_EQ(node.receive(got), RecvStatus::kEmpty);
  EXPECT_EQ(bus.tx_counters().controller_heartbeats, 2U);
}

TEST(drivers_CanCoilBus, ControllerHeartbeatKeepsAFixedScheduleWhateverTheLoopPeriod) {
  auto created = CanCoilBus::create(link_config());
  ASSERT_TRUE(created.bus) << created.error;
  CanCoilBus& bus = *created.bus;
  // A loop whose cycles are 1.03 ms apart, polled for 10.3 s of its time (10,000 cycles). On a fixed
  // 100 ms schedule from the first poll, a heartbeat is due at 0, 100, ..., 10,300 ms: the cycle at or
  // after each sends it, 104 in all (10,300 is the 10,000th cycle: 10,000 x 1.03). Re-anchored on the
  // sending cycle, each period would last ceil(100 / 1.03) = 98 cycles = 100.94 ms: 103 in all.
  constexpr std::int64_t kCycleNs = 1'030'000;
  for (std::int64_t k = 0; k <= 10'000; ++k) bus.poll(k * kCycleNs);
  EXPECT_EQ(bus.tx_counters().controller_heartbeats, 104U);
}

TEST(drivers_CanCoilBus, ALoopStallLongerThanAPeriodSendsOneHeartbeatNotABurst) {
  auto created = CanCoilBus::create(link_config());
  ASSERT_TRUE(created.bus) << created.error;
  CanCoilBus& bus = *created.bus;
  bus.poll(0);            // sent: the first poll, the schedule starts here
  bus.poll(350 * kMs);    // 100, 200 and 300 ms were missed: one heartbeat now, the next due at 450 ms
  bus.poll(351 * kMs);
  EXPECT_EQ(bus.tx_counters().controller_heartbeats, 2U);
  bus.poll(449 * kMs);
  EXPECT_EQ(bus.tx_counters().controller_heartbeats, 2U);
  bus.poll(450 * kMs);
  EXPECT_EQ(bus.tx_counters().controller_heartbeats, 3U);
}

TEST(drivers_CanCoilBus, ControllerHeartbeatSaysWhatTheControllerReported) {
  auto created = CanCoilBus::create(link_config());
  ASSERT_TRUE(created.bus) << created.error;
  CanSocketOptions o = options();
  o.filters = {{heartbeat_id(0x7F), 0x7FF}};
  CanSocket node = open_or_die(o);
  CanCoilBus& bus = *created.bus;
  const control::CoilVector zero = control::CoilVector::Zero(4);
  auto state_sent_at = [&](std::int64_t t_ns) {
    bus.poll(t_ns);
    Received got;
    if (!receive_frame(node, got)) return -1;
    const auto hb = decode_heartbeat(got.frame);
    return hb.ok() ? static_cast<int>(hb.message.state) : -2;
  };
  // Before any report: the controller is starting (CiA 301 pre-operational, 0x7F).
  EXPECT_EQ(state_sent_at(0), 0x7F);
  bus.report_state(hal::ControllerState::kOperational);
  ASSERT_EQ(bus.write_currents(zero), hal::WriteResult::kOk);
  EXPECT_EQ(state_sent_at(100 * kMs), 0x05);
  // A latched fault: the safe state, then zero setpoints every cycle. The byte stays stopped (0x04):
  // sending setpoints, even zero ones, does not make the controller operational again.
  bus.report_state(hal::ControllerState::kStopped);
  ASSERT_EQ(bus.write_safe_state(), hal::WriteResult::kOk);
  ASSERT_EQ(bus.write_currents(zero), hal::WriteResult::kOk);
  EXPECT_EQ(state_sent_at(200 * kMs), 0x04);
  ASSERT_EQ(bus.write_currents(zero), hal::WriteResult::kOk);
  EXPECT_EQ(state_sent_at(300 * kMs), 0x04);
  // After the operator's reset the controller starts its drivers again.
  bus.report_state(hal::ControllerState::kStarting);
  EXPECT_EQ(state_sent_at(400 * kMs), 0x7F);
}

TEST(drivers_CanCoilBus, ASecondSenderOnTheSetpointIdentifiersIsCountedNotItsOwnFrames) {
  auto created = CanCoilBus::create(link_config());
  ASSERT_TRUE(created.bus) << created.error;
  CanCoilBus& bus = *created.bus;
  CanSocket forger = open_or_die(options());
  // The bus's own setpoints, SYNC and NMT start (sent by create()) do not come back to its socket.
  ASSERT_EQ(bus.write_currents(control::CoilVector::Zero(4)), hal::WriteResult::kOk);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(bus.poll(0).foreign_sender, 0U);
  // The same frames from another socket pass the receive filters and are counted with their identifier.
  Frame f{setpoint_group_id(1), 8, false, {}};
  ASSERT_EQ(forger.send(f), SendStatus::kOk);
  ASSERT_EQ(forger.send(encode(Sync{0})), SendStatus::kOk);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const hal::DriverReport& r = bus.poll(kMs);
  EXPECT_EQ(r.foreign_sender, 2U);
  EXPECT_EQ(r.foreign_sender_id, kIdSync);
}

TEST(drivers_CanCoilBus, AFloodOfAnotherSenderIsMeasuredAsBusLoadItsOwnTrafficIsNot) {
  auto created = CanCoilBus::create(link_config());  // classic frames at 1 Mbit/s: 1 us a bit
  ASSERT_TRUE(created.bus) << created.error;
  CanCoilBus& bus = *created.bus;
  // Its own frames come back to its monitor socket: NMT start (2 bytes, 63 bits), one setpoint frame for
  // the four coils (8 bytes, 111 bits), the SYNC (1 byte, 55 bits) and the first poll's controller
  // heartbeat, sent before it measures (5 bytes, 87 bits): bus_load_monitor.hpp's lengths, within one
  // 20 ms window.
  ASSERT_EQ(bus.write_currents(control::CoilVector::Zero(4)), hal::WriteResult::kOk);
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const hal::DriverReport& quiet = bus.poll(0);
  EXPECT_DOUBLE_EQ(quiet.bus_load, (63 + 111 + 55 + 87) * 1e-6 / 20e-3);
  EXPECT_FALSE(quiet.bus_overloaded);
  // A babbling node on the highest priority: 400 frames of 8 bytes as fast as its socket takes them,
  // 44.4 ms of bus time, sent within a few ms: more than the 20 ms window can hold, so at least the
  // 0.9 limit whatever this host's scheduling spreads them over up to 40 ms.
  CanSocket flood = open_or_die(options());
  Frame f{0x001, 8, false, {}};
  for (int k = 0; k < 400; ++k) ASSERT_EQ(flood.send(f), SendStatus::kOk);
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  bool overloaded = false;
  for (int k = 0; k < 4 && !overloaded; ++k) overloaded = bus.poll(kMs * (k + 1)).bus_overloaded;  // 256 a poll
  EXPECT_TRUE(overloaded);
  EXPECT_GE(bus.poll(5 * kMs).bus_load_peak, 0.9);
  // The flood over: 30 ms later the window holds only the controller's next cycle.
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  ASSERT_EQ(bus.write_currents(control::CoilVector::Zero(4)), hal::WriteResult::kOk);
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const hal::DriverReport& after = bus.poll(40 * kMs);
  EXPECT_FALSE(after.bus_overloaded);
  EXPECT_DOUBLE_EQ(after.bus_load, (111 + 55) * 1e-6 / 20e-3);
  EXPECT_EQ(bus.bus_load().frames(), 4U + 400U + 2U);
}

TEST(drivers_CanCoilBus, SafeStateSendsZeroSetpointsThenNmtStop) {
  auto created = CanCoilBus::create(link_config());
  ASSERT_TRUE(created.bus) << created.error;
  CanSocket node = open_or_die(options());
  ASSERT_EQ(created.bus->write_safe_state(), hal::WriteResult::kOk);
  Received got;
  ASSERT_TRUE(receive_frame(node, got));
  EXPECT_EQ(decode_setpoint_group(got.frame).message.current_counts, (std::array<std::int16_t, 4>{}));
  ASSERT_TRUE(receive_frame(node, got));
  EXPECT_TRUE(decode_sync(got.frame).ok());
  ASSERT_TRUE(receive_frame(node, got));
  EXPECT_EQ(decode_nmt(got.frame).message.command, NmtCommand::kStop);
}

TEST(drivers_CanCoilBus, InterfaceDownMidRunIsReportedWithoutCrashing) {
  auto created = CanCoilBus::create(link_config());
  ASSERT_TRUE(created.bus) << created.error;
  CanCoilBus& bus = *created.bus;
  control::CoilVector i = control::CoilVector::Zero(4);
  ASSERT_TRUE(ip("down"));
  const hal::WriteResult w = bus.write_currents(i);
  const bool down_reported = bus.poll(0).interface_down;
  ASSERT_TRUE(ip("up"));
  EXPECT_EQ(w, hal::WriteResult::kInterfaceDown);
  EXPECT_TRUE(down_reported);
  EXPECT_EQ(bus.write_currents(i), hal::WriteResult::kOk);
  EXPECT_FALSE(bus.poll(200 * kMs).interface_down);
}

TEST(drivers_CanCoilBus, InvalidConfigurationIsRefusedBeforeOpening) {
  CanLinkConfig c = link_config();
  c.coils[0].channel = 16;
  const auto created = CanCoilBus::create(c);
  EXPECT_FALSE(created.bus);
  EXPECT_EQ(created.error, "can link: coils[0].channel = 16 is outside the allowed range [0, 15]");
}

}  // namespace
}  // namespace ema::drivers::can
