#include "firmware/system_check/can_link_check.hpp"

#include <gtest/gtest.h>
#include <linux/can/netlink.h>

#include <algorithm>

namespace ema::firmware::system_check {
namespace {

using drivers::can::CanLinkConfig;

// 8 coils on 8 nodes, classic CAN at 1 Mbit/s, 3-cycle watchdog (the protocol's defaults).
CanLinkConfig eight_coils() {
  CanLinkConfig c;
  c.interface_name = "can0";
  for (std::uint8_t n = 1; n <= 8; ++n) {
    c.node_ids.push_back(n);
    c.coils.push_back({n, 0});
  }
  return c;
}

// A healthy can0 as a CAN controller's driver reports it.
CanLinkFacts healthy_can0() {
  CanLinkFacts f;
  f.name = "can0";
  f.exists = true;
  f.kind = "can";
  f.can_type = true;
  f.up = true;
  f.txqueuelen = 1000;
  f.has_can_info = true;
  f.state = CAN_STATE_ERROR_ACTIVE;
  f.bitrate_bps = 1000000;
  f.restart_ms = 100;
  f.ctrlmode = CAN_CTRLMODE_BERR_REPORTING;
  return f;
}

CheckLine named(const std::vector<CheckLine>& lines, const std::string& name) {
  const auto it = std::find_if(lines.begin(), lines.end(), [&](const CheckLine& l) { return l.name == name; });
  if (it == lines.end()) throw std::runtime_error("no line " + name);
  return *it;
}

TEST(TxBurst, EightClassicCoilsNeedEighteenFrames) {
  // Classic: 4 coils per setpoint frame -> 2 frames + SYNC = 3 per cycle; x 3 watchdog cycles = 9; plus the
  // controller heartbeat and an NMT start for each of 8 nodes = 9 more: 18. One cycle at worst: 3 + 9 = 12.
  const TxBurst b = tx_burst(eight_coils());
  EXPECT_EQ(b.per_cycle, 3);
  EXPECT_EQ(b.required(), 18);
  EXPECT_EQ(b.worst_cycle(), 12);
}

TEST(TxBurst, FdSendsOneSetpointFrame) {
  CanLinkConfig c = eight_coils();
  c.fd = true;
  EXPECT_EQ(tx_burst(c).per_cycle, 2);  // one FD frame + SYNC
}

TEST(CanLink, HealthyControllerPassesEveryLine) {
  const auto lines = check_can_link(healthy_can0(), eight_coils());
  ASSERT_EQ(lines.size(), 6u);  // interface, state, bit rate, restart-ms, txqueuelen, error reporting
  for (const CheckLine& l : lines) EXPECT_EQ(l.outcome, Outcome::kPass) << format_line(l);
}

TEST(CanLink, MissingInterfaceIsOneFailure) {
  CanLinkFacts f;
  f.name = "can0";
  const auto lines = check_can_link(f, eight_coils());
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].outcome, Outcome::kFail);
  EXPECT_EQ(lines[0].found, "no interface can0");
}

TEST(CanLink, DownInterfaceFails) {
  CanLinkFacts f = healthy_can0();
  f.up = false;
  f.state = CAN_STATE_STOPPED;
  const auto lines = check_can_link(f, eight_coils());
  EXPECT_EQ(named(lines, "can interface").outcome, Outcome::kFail);
  EXPECT_EQ(named(lines, "can interface").fix, "ip link set can0 up");
  EXPECT_EQ(named(lines, "can state").outcome, Outcome::kFail);
}

TEST(CanLink, BusOffFailsErrorPassiveWarns) {
  CanLinkFacts f = healthy_can0();
  f.state = CAN_STATE_BUS_OFF;
  EXPECT_EQ(named(check_can_link(f, eight_coils()), "can state").outcome, Outcome::kFail);
  f.state = CAN_STATE_ERROR_PASSIVE;
  EXPECT_EQ(named(check_can_link(f, eight_coils()), "can state").outcome, Outcome::kWarn);
}

TEST(CanLink, BitRateWithinHalfAPercentPassesBeyondFails) {
  // 0.5 % of 1 Mbit/s is 5000 bit/s.
  CanLinkFacts f = healthy_can0();
  f.bitrate_bps = 995000;
  EXPECT_EQ(named(check_can_link(f, eight_coils()), "can bit rate").outcome, Outcome::kPass);
  f.bitrate_bps = 500000;
  const CheckLine l = named(check_can_link(f, eight_coils()), "can bit rate");
  EXPECT_EQ(l.outcome, Outcome::kFail);
  EXPECT_NE(l.fix.find("bitrate 1000000"), std::string::npos) << l.fix;
}

TEST(CanLink, FdConfigurationNeedsFdModeAndTheDataRate) {
  CanLinkConfig c = eight_coils();
  c.fd = true;  // data phase 5 Mbit/s by default
  CanLinkFacts f = healthy_can0();
  EXPECT_EQ(named(check_can_link(f, c), "can fd data rate").outcome, Outcome::kFail);  // FD off
  f.ctrlmode |= CAN_CTRLMODE_FD;
  f.data_bitrate_bps = 5000000;
  EXPECT_EQ(named(check_can_link(f, c), "can fd data rate").outcome, Outcome::kPass);
  f.data_bitrate_bps = 2000000;
  EXPECT_EQ(named(check_can_link(f, c), "can fd data rate").outcome, Outcome::kFail);
}

TEST(CanLink, RestartMsZeroAndBerrOffWarn) {
  CanLinkFacts f = healthy_can0();
  f.restart_ms = 0;
  f.ctrlmode = 0;
  const auto lines = check_can_link(f, eight_coils());
  EXPECT_EQ(named(lines, "can restart-ms").outcome, Outcome::kWarn);
  EXPECT_EQ(named(lines, "can error reporting").outcome, Outcome::kWarn);
}

TEST(CanLink, TxQueueBelowOneCycleFailsBelowTheWatchdogWindowWarns) {
  // Required 18, one cycle at worst 12 (TxBurst.EightClassicCoilsNeedEighteenFrames). The kernel's
  // default txqueuelen of CAN devices, 10, is below one cycle.
  CanLinkFacts f = healthy_can0();
  f.txqueuelen = 10;
  EXPECT_EQ(named(check_can_link(f, eight_coils()), "can txqueuelen").outcome, Outcome::kFail);
  f.txqueuelen = 12;
  const CheckLine l = named(check_can_link(f, eight_coils()), "can txqueuelen");
  EXPECT_EQ(l.outcome, Outcome::kWarn);
  EXPECT_EQ(l.fix, "ip link set can0 txqueuelen 18");
  f.txqueuelen = 18;
  EXPECT_EQ(named(check_can_link(f, eight_coils()), "can txqueuelen").outcome, Outcome::kPass);
}

TEST(CanLink, VcanWarnsItHasNoBitTiming) {
  CanLinkFacts f;
  f.name = "can0";
  f.exists = true;
  f.kind = "vcan";
  f.can_type = true;
  f.up = true;
  f.txqueuelen = 0;
  const auto lines = check_can_link(f, eight_coils());
  EXPECT_EQ(named(lines, "can interface").outcome, Outcome::kWarn);
  for (const char* name : {"can state", "can bit rate", "can restart-ms", "can error reporting"}) {
    EXPECT_EQ(named(lines, name).outcome, Outcome::kWarn) << name;
    EXPECT_EQ(named(lines, name).found, "vcan: no bit timing, virtual bus") << name;
  }
  // vcan delivers each frame within the write: no queue to overflow.
  EXPECT_EQ(named(lines, "can txqueuelen").outcome, Outcome::kPass);
}

TEST(CanLinkFacts, LoopbackIsPresentButNotCan) {
  // The kernel's own lo, read over netlink.
  const CanLinkFacts f = read_can_link("lo");
  ASSERT_TRUE(f.error.empty()) << f.error;
  EXPECT_TRUE(f.exists);
  EXPECT_FALSE(f.can_type);
  EXPECT_EQ(check_can_link(f, eight_coils())[0].outcome, Outcome::kFail);
}

TEST(CanLinkFacts, AMissingInterfaceDoesNotExist) {
  const CanLinkFacts f = read_can_link("emanocan9");
  EXPECT_TRUE(f.error.empty()) << f.error;
  EXPECT_FALSE(f.exists);
}

}  // namespace
}  // namespace ema::firmware::system_check
