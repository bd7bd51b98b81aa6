// SocketCAN error frames decoded into bus state changes (linux/can/error.h layout).
#include "drivers/can/socketcan.hpp"

#include <gtest/gtest.h>

#include <linux/can/error.h>

namespace ema::drivers::can {
namespace {

TEST(drivers_ErrorFrame, BusOffFlag) {
  const std::uint8_t data[8] = {};
  EXPECT_TRUE(decode_error_frame(CAN_ERR_BUSOFF, data).bus_off);
}

TEST(drivers_ErrorFrame, ControllerPassiveStateInByte1) {
  const std::uint8_t data[8] = {0, CAN_ERR_CRTL_TX_PASSIVE, 0, 0, 0, 0, 0, 0};
  const BusEvent e = decode_error_frame(CAN_ERR_CRTL, data);
  EXPECT_TRUE(e.error_passive);
  EXPECT_FALSE(e.bus_off);
}

TEST(drivers_ErrorFrame, BackToErrorActive) {
  const std::uint8_t data[8] = {0, CAN_ERR_CRTL_ACTIVE, 0, 0, 0, 0, 0, 0};
  EXPECT_TRUE(decode_error_frame(CAN_ERR_CRTL, data).back_to_active);
}

TEST(drivers_ErrorFrame, RestartedAndErrorCounters) {
  const std::uint8_t data[8] = {0, 0, 0, 0, 0, 0, 130, 7};
  const BusEvent e = decode_error_frame(CAN_ERR_RESTARTED | CAN_ERR_CNT, data);
  EXPECT_TRUE(e.restarted);
  EXPECT_EQ(e.tx_error_count, 130);
  EXPECT_EQ(e.rx_error_count, 7);
}

TEST(drivers_ErrorFrame, CrtlBitsAreIgnoredWithoutTheCrtlClass) {
  const std::uint8_t data[8] = {0, CAN_ERR_CRTL_RX_PASSIVE, 0, 0, 0, 0, 0, 0};
  EXPECT_FALSE(decode_error_frame(CAN_ERR_PROT, data).error_passive);
}

}  // namespace
}  // namespace ema::drivers::can
