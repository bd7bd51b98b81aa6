// The bus load measured from the frames seen: frame times from the field lengths of ISO 11898-1, the
// window, and a flood beyond what any bus carries.
#include "drivers/can/bus_load_monitor.hpp"

#include <gtest/gtest.h>

namespace ema::drivers::can {
namespace {

constexpr std::int64_t kUs = 1'000;
constexpr std::int64_t kMs = 1'000'000;

Frame classic(int len) {
  Frame f;
  f.id = 0x001;
  f.len = static_cast<std::uint8_t>(len);
  return f;
}

TEST(drivers_BusLoadMonitor, ClassicFrameTimeIsItsFieldsWithoutStuffBits) {
  // SOF 1 + identifier 11 + RTR 1 + IDE 1 + r0 1 + DLC 4 = 19, data 8 per byte, CRC 15 + delimiter 1,
  // ACK slot and delimiter 2, EOF 7, intermission 3: 47 bits with no data, 111 with 8 bytes; at 1 Mbit/s
  // one bit is 1 us. An extended identifier's header is SOF 1 + base identifier 11 + SRR 1 + IDE 1 +
  // extension 18 + RTR 1 + r1 1 + r0 1 + DLC 4 = 39 bits: 20 more.
  EXPECT_EQ(frame_bus_time_ns(classic(0), false, 1e6, 5e6), 47 * kUs);
  EXPECT_EQ(frame_bus_time_ns(classic(8), false, 1e6, 5e6), 111 * kUs);
  EXPECT_EQ(frame_bus_time_ns(classic(8), true, 1e6, 5e6), 131 * kUs);
  EXPECT_EQ(frame_bus_time_ns(classic(8), false, 500e3, 5e6), 222 * kUs);
}

TEST(drivers_BusLoadMonitor, FdFrameTimeSplitsItsPhasesAtTheTwoBitRates) {
  // At the nominal rate: SOF 1 + identifier 11 + RRS 1 + IDE 1 + FDF 1 + res 1 + BRS 1 = 17, then ACK 2,
  // EOF 7, intermission 3: 29 bits, 29 us at 1 Mbit/s. At the data rate: ESI 1 + DLC 4, the data, the
  // stuff count and CRC-21 with their fixed stuff bits and the delimiter (33 bits above 16 bytes): for
  // 64 bytes 5 + 512 + 33 = 550 bits, 110 us at 5 Mbit/s.
  Frame f;
  f.fd = true;
  f.len = 64;
  EXPECT_EQ(frame_bus_time_ns(f, false, 1e6, 5e6), 29 * kUs + 110 * kUs);
  // 8 bytes: CRC-17 field with its stuff count and fixed stuff bits, 28 bits: 5 + 64 + 28 = 97 bits.
  f.len = 8;
  // 97 bits at 5 Mbit/s are 19.4 us.
  EXPECT_EQ(frame_bus_time_ns(f, false, 1e6, 5e6), 29 * kUs + 19'400);
}

TEST(drivers_BusLoadMonitor, LoadIsTheBusTimeOfTheWindowsFramesOverTheWindow) {
  BusLoadMonitor m(1e6, 5e6);  // 20 ms window
  // 100 frames of 8 bytes (111 us each) over 10 ms: 11.1 ms of bus time in the window, a load of 0.555.
  for (int k = 0; k < 100; ++k) m.on_frame(classic(8), false, k * 100 * kUs);
  EXPECT_DOUBLE_EQ(m.load(10 * kMs), 100 * 111e-6 / 20e-3);
  // At 25 ms the window [5, 25] ms holds the frames stamped from 5 ms on: 50 of them.
  EXPECT_DOUBLE_EQ(m.load(25 * kMs), 50 * 111e-6 / 20e-3);
  // 40 ms after the last frame none is left; the peak stays.
  EXPECT_DOUBLE_EQ(m.load(50 * kMs), 0.0);
  EXPECT_DOUBLE_EQ(m.peak(), 100 * 111e-6 / 20e-3);
  EXPECT_EQ(m.frames(), 100U);
  EXPECT_EQ(m.overflowed(), 0U);
}

TEST(drivers_BusLoadMonitor, AFloodBeyondAnyBusSaturatesTheWindowAndIsCounted) {
  BusLoadMonitor m(1e6, 5e6);
  const std::size_t n = BusLoadMonitor::kCapacity + 10;
  for (std::size_t k = 0; k < n; ++k) m.on_frame(classic(0), false, static_cast<std::int64_t>(k) * kUs);
  EXPECT_EQ(m.overflowed(), 10U);
  // The kept frames alone, 47 us each, are kCapacity x 47 us of bus time: above the window itself.
  const double kept = static_cast<double>(BusLoadMonitor::kCapacity) * 47e-6 / 20e-3;
  EXPECT_DOUBLE_EQ(m.load(static_cast<std::int64_t>(n) * kUs), kept);
  EXPECT_GT(kept, 1.0);
}

}  // namespace
}  // namespace ema::drivers::can
