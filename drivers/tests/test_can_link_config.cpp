// CanLinkConfig::validate() names the offending field, its value and the allowed range.
#include "drivers/can/can_link_config.hpp"

#include <gtest/gtest.h>

namespace ema::drivers::can {
namespace {

CanLinkConfig four_coils() {
  CanLinkConfig c;
  c.node_ids = {1, 2};
  c.coils = {{1, 0}, {1, 1}, {2, 0}, {2, 1}};
  return c;
}

std::string error_of(const CanLinkConfig& c) { return c.validate().value_or("(accepted)"); }

TEST(drivers_CanLinkConfig, DefaultsWithNodesAndCoilsAreAccepted) {
  EXPECT_EQ(four_coils().validate(), std::nullopt);
}

TEST(drivers_CanLinkConfig, NodeIdZeroIsRefusedWithItsRange) {
  CanLinkConfig c = four_coils();
  c.node_ids[1] = 0;
  c.coils = {{1, 0}};
  EXPECT_EQ(error_of(c), "can link: node_ids[1] = 0 is outside the allowed range [1, 127]");
}

TEST(drivers_CanLinkConfig, DuplicateNodeIsRefused) {
  CanLinkConfig c = four_coils();
  c.node_ids = {1, 2, 1};
  EXPECT_NE(error_of(c).find("node_ids[2] = 1 repeats node_ids[0]"), std::string::npos) << error_of(c);
}

TEST(drivers_CanLinkConfig, CoilOnAnUnknownNodeIsRefused) {
  CanLinkConfig c = four_coils();
  c.coils[3].node_id = 9;
  EXPECT_EQ(error_of(c), "can link: coils[3].node_id = 9 is not one of node_ids");
}

TEST(drivers_CanLinkConfig, TwoCoilsOnOneChannelAreRefused) {
  CanLinkConfig c = four_coils();
  c.coils[2] = {1, 1};
  EXPECT_NE(error_of(c).find("coils[2] = (node 1, channel 1) repeats coils[1]"), std::string::npos);
}

TEST(drivers_CanLinkConfig, MoreThanSixteenCoilsAreRefused) {
  CanLinkConfig c = four_coils();
  c.coils.resize(17);
  EXPECT_EQ(error_of(c), "can link: coils (count) = 17 is outside the allowed range [1, 16]");
}

TEST(drivers_CanLinkConfig, ShortHeartbeatTimeoutFactorIsRefused) {
  CanLinkConfig c = four_coils();
  c.heartbeat_timeout_factor = 1.0;
  EXPECT_EQ(error_of(c), "can link: heartbeat_timeout_factor = 1 is outside the allowed range [1.5, 10]");
}

TEST(drivers_CanLinkConfig, NonFiniteLoopRateIsRefused) {
  CanLinkConfig c = four_coils();
  c.loop_rate_hz = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(error_of(c).find("loop_rate_hz = nan"), std::string::npos) << error_of(c);
}

TEST(drivers_CanLinkConfig, ControllerIdClashingWithANodeIsRefused) {
  CanLinkConfig c = four_coils();
  c.controller_node_id = 2;
  EXPECT_EQ(error_of(c), "can link: node_ids[1] = 2 equals controller_node_id");
}

TEST(drivers_CanLinkConfig, OverloadedBusIsRefused) {
  // 4 coils at 10 kHz on classic CAN: 10,000 x (135 + 65) bit = 2 Mbit/s of setpoints alone.
  CanLinkConfig c = four_coils();
  c.loop_rate_hz = 10e3;
  EXPECT_NE(error_of(c).find("exceeds the 70 % limit"), std::string::npos) << error_of(c);
}

}  // namespace
}  // namespace ema::drivers::can
