// Frame bit counts and the worst-case bus load of the default configuration.
#include "drivers/can/bus_load.hpp"
#include "drivers/can/can_link_config.hpp"

#include <gtest/gtest.h>

namespace ema::drivers::can {
namespace {

TEST(drivers_FrameBits, ClassicEightByteStandardFrameIs111NominalAnd135Worst) {
  // Stuffed part: 19 header + 64 data + 16 CRC field = 99 bits; + 9 footer + 3 intermission = 111.
  // Worst case adds (99 - 1) / 4 = 24 stuff bits: 135 (Linux can/length.h figures).
  EXPECT_EQ(classic_frame_bits(8, false, false), 111);
  EXPECT_EQ(classic_frame_bits(8, false, true), 135);
}

TEST(drivers_FrameBits, ClassicEightByteExtendedFrameIs131NominalAnd160Worst) {
  // 39 + 64 + 16 = 119 stuffed bits, + 12 = 131; (119 - 1) / 4 = 29 stuff bits: 160.
  EXPECT_EQ(classic_frame_bits(8, true, false), 131);
  EXPECT_EQ(classic_frame_bits(8, true, true), 160);
}

TEST(drivers_FrameBits, ClassicFramesOfOtherLengths) {
  // SYNC (1 byte): 19 + 8 + 16 = 43, (43 - 1) / 4 = 10: 43 + 10 + 12 = 65.
  // Heartbeat (5 bytes): 19 + 40 + 16 = 75, (75 - 1) / 4 = 18: 75 + 18 + 12 = 105.
  EXPECT_EQ(classic_frame_bits(1, false, true), 65);
  EXPECT_EQ(classic_frame_bits(5, false, true), 105);
  EXPECT_EQ(classic_frame_bits(0, false, false), 47);
}

TEST(drivers_FrameBits, Fd64ByteStandardFrameIs579NominalAnd712Worst) {
  // Stuffed part: 22 header + 512 data = 534; + 33 CRC21 field + 9 + 3 = 579.
  // Worst case: (534 - 1) / 4 = 133 stuff bits: 712.
  EXPECT_EQ(fd_frame_bits(64, false, false).total(), 579);
  EXPECT_EQ(fd_frame_bits(64, false, true).total(), 712);
}

TEST(drivers_FrameBits, Fd64ByteFrameTakesAbout170UsAt1And5Mbits) {
  // Nominal-rate part: SOF..BRS = 17 bits + (17 - 1) / 4 = 4 stuff bits, + 12 footer/intermission = 33.
  // Data-rate part: the remaining 712 - 33 = 679 bits. 33 us + 679 / 5 us = 168.8 us.
  const FdFrameBits b = fd_frame_bits(64, false, true);
  EXPECT_EQ(b.nominal_phase, 33);
  EXPECT_EQ(b.data_phase, 679);
  EXPECT_NEAR(b.nominal_phase / 1e6 + b.data_phase / 5e6, 168.8e-6, 1e-12);
}

TEST(drivers_BusLoad, EightCoilsClassicAt1kHzStaysAtOrBelowHalfTheBus) {
  // Defaults, 8 coils on 8 nodes, classic CAN at 1 Mbit/s, worst-case stuffing:
  //   setpoints  2 frames (4 currents each) x 1000/s x 135 bit = 270,000 bit/s
  //   SYNC       1000/s x 65 bit                                =  65,000
  //   status     8 channels / 20 ms = 400/s x 135 bit           =  54,000
  //   heartbeats 8 nodes / 100 ms = 80/s x 105 bit               =   8,400
  //   controller heartbeat 10/s x 105 bit                        =   1,050
  //   total                                                      = 398,450 bit/s = 39.845 %
  CanLinkConfig c;
  for (std::uint8_t n = 1; n <= 8; ++n) {
    c.node_ids.push_back(n);
    c.coils.push_back({n, 0});
  }
  const BusLoad load = compute_bus_load(c.bus_load_input());
  EXPECT_NEAR(load.total, 0.39845, 1e-12);
  EXPECT_LE(load.total, 0.50);
  EXPECT_EQ(c.validate(), std::nullopt);
}

TEST(drivers_BusLoad, EightCoilsOnCanFdTakeOneShortFramePerCycle) {
  // 32-byte FD frame: stuffed 22 + 256 = 278 -> 278 + 69 = 347; nominal part 21 + 12 = 33 bits,
  // data part 347 - 21 + 33 (CRC21 field) = 359 bits: 33 us + 71.8 us = 104.8 us, x 1000/s = 10.48 %.
  BusLoadInput in;
  in.fd = true;
  const BusLoad load = compute_bus_load(in);
  EXPECT_NEAR(load.lines[0].load, 0.1048, 1e-12);
  EXPECT_NEAR(load.total, 0.1048 + 0.065 + 0.054 + 0.0084 + 0.00105, 1e-12);
}

TEST(drivers_BusLoad, SixteenCoilsOnClassicCanAreRefusedWithTheNumbers) {
  // 4 x 135 x 1000 + 65,000 + 800 x 135 + 160 x 105 + 1,050 = 730,850 bit/s = 73.1 % > 70 %.
  BusLoadInput in;
  in.coil_count = 16;
  in.node_count = 16;
  EXPECT_NEAR(compute_bus_load(in).total, 0.73085, 1e-12);
  const auto refusal = check_bus_load(in);
  ASSERT_TRUE(refusal.has_value());
  EXPECT_NE(refusal->find("73.1 %"), std::string::npos) << *refusal;
  EXPECT_NE(refusal->find("70 %"), std::string::npos) << *refusal;
  EXPECT_NE(refusal->find("16 coils"), std::string::npos) << *refusal;
}

TEST(drivers_BusLoad, LoadScalesInverselyWithTheBitRate) {
  BusLoadInput in;
  const double at_1m = compute_bus_load(in).total;
  in.nominal_bitrate_bps = 500e3;
  EXPECT_NEAR(compute_bus_load(in).total, 2 * at_1m, 1e-12);
}

}  // namespace
}  // namespace ema::drivers::can
