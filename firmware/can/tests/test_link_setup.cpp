// The SocketCAN settings derived from a link configuration (firmware/can/link_setup.hpp).
#include "firmware/can/link_setup.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {

using ema::drivers::can::CanLinkConfig;
using ema::drivers::can::CoilChannel;
using ema::firmware::can::link_setup;

CanLinkConfig link_with(int coils, bool fd) {
  CanLinkConfig c;
  c.interface_name = "can1";
  c.fd = fd;
  c.nominal_bitrate_bps = 500e3;
  c.data_bitrate_bps = 4e6;
  for (int i = 0; i < coils; ++i) {
    c.node_ids.push_back(static_cast<std::uint8_t>(i + 1));
    c.coils.push_back(CoilChannel{static_cast<std::uint8_t>(i + 1), 0});
  }
  return c;
}

TEST(LinkSetup, ClassicEightCoilsOnEightNodesQueueTenOfTheBusiestCycles) {
  // 8 coils in frames of 4: 2 setpoint frames, SYNC, the controller heartbeat, NMT to 8 nodes = 12 frames;
  // 10 cycles of them = 120.
  const auto s = link_setup(link_with(8, false));
  EXPECT_EQ(s.frames_per_busiest_cycle, 12);
  EXPECT_EQ(s.txqueuelen, 120);
  EXPECT_FALSE(s.fd);
  EXPECT_EQ(s.data_bitrate_bps, 0);
}

TEST(LinkSetup, FdSixteenCoilsSendOneSetpointFrame) {
  // CAN FD: 1 setpoint frame for all 16 coils, SYNC, heartbeat, NMT to 16 nodes = 19 frames; x 10 = 190.
  const auto s = link_setup(link_with(16, true));
  EXPECT_EQ(s.frames_per_busiest_cycle, 19);
  EXPECT_EQ(s.txqueuelen, 190);
  EXPECT_EQ(s.data_bitrate_bps, 4'000'000);
}

TEST(LinkSetup, BitRatesAndInterfaceComeFromTheConfigurationAndBusOffRestarts) {
  const auto s = link_setup(link_with(2, false));
  EXPECT_EQ(s.interface_name, "can1");
  EXPECT_EQ(s.bitrate_bps, 500'000);
  EXPECT_GT(s.restart_ms, 0);  // 0 would leave a bus-off interface off for good
}

TEST(LinkSetup, PrintsOneKeyValuePerSetting) {
  const auto text = ema::firmware::can::format_link_setup(link_setup(link_with(2, true)));
  // 1 FD setpoint frame, SYNC, heartbeat, 2 NMT = 5 frames, x 10 = 50.
  EXPECT_EQ(text, "interface=can1\nbitrate=500000\nfd=on\ndbitrate=4000000\nrestart_ms=" +
                      std::to_string(ema::firmware::can::kRestartMs) + "\ntxqueuelen=50\n");
}

}  // namespace
