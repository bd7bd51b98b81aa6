// [can] parsing: the shipped HIL scenario loads, and bad values are refused naming file, key and value.
#include "firmware/sim/scenario.hpp"
#include "firmware/config/config_reader.hpp"
#include "tests/support/config_error.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>

namespace {

using ema::firmware::load_scenario;

// A scenario file in the test's temporary directory that includes the shipped feasible scenario.
class TempScenario {
 public:
  explicit TempScenario(const std::string& can_section) {
    path_ = ::testing::TempDir() + "test_can_" + std::to_string(::getpid()) + ".toml";
    std::ofstream f(path_);
    f << "include = \"" << EMA_CONFIG_DIR << "/feasible_eq29_1d.toml\"\n[hal]\nkind = \"can\"\n"
      << "[joystick]\nsource = \"scripted\"\n\n" << can_section;
  }
  ~TempScenario() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

std::string refusal(const std::string& can_section) {
  TempScenario s(can_section);
  return ema::testing::config_error(s.path());
}

TEST(firmware_can_Config, ShippedHilScenarioLoadsWithItsLink) {
  const auto c = load_scenario(std::string(EMA_CONFIG_DIR) + "/hil_feasible_eq29_1d.toml");
  ASSERT_TRUE(c.can.present);
  EXPECT_EQ(c.can.link.interface_name, "vcan0");
  ASSERT_EQ(c.can.link.node_ids.size(), 2U);
  ASSERT_EQ(c.can.link.coils.size(), 2U);
  EXPECT_EQ(c.can.link.coils[1].node_id, 2);
  EXPECT_EQ(c.can.link.coils[1].channel, 0);  // first coil of its node
  EXPECT_EQ(c.can.link.loop_rate_hz, c.rate_hz);
}

TEST(firmware_can_Config, MissingCanSectionIsRefused) {
  EXPECT_NE(refusal("").find("[can]"), std::string::npos);
}

TEST(firmware_can_Config, NodeIdOutOfRangeNamesKeyAndValue) {
  const std::string e = refusal("[can]\ninterface = \"vcan0\"\nnode_ids = [1, 200]\ncoil_nodes = [1, 1]\n");
  EXPECT_NE(e.find("can.node_ids"), std::string::npos) << e;
  EXPECT_NE(e.find("200"), std::string::npos) << e;
  EXPECT_NE(e.find("test_can_"), std::string::npos) << e;  // the file
}

TEST(firmware_can_Config, CoilMapMustCoverEveryCoil) {
  // [coils] has 2 coils: a map of 3 entries is refused.
  const std::string e = refusal("[can]\ninterface = \"vcan0\"\nnode_ids = [1]\ncoil_nodes = [1, 1, 1]\n");
  EXPECT_NE(e.find("can.coil_nodes"), std::string::npos) << e;
}

TEST(firmware_can_Config, CoilOnAnUnconfiguredNodeIsRefusedByTheLinkCheck) {
  const std::string e = refusal("[can]\ninterface = \"vcan0\"\nnode_ids = [1]\ncoil_nodes = [1, 3]\n");
  EXPECT_NE(e.find("[can] refused"), std::string::npos) << e;
}

TEST(firmware_can_Config, UnknownKeyIsRefused) {
  const std::string e =
      refusal("[can]\ninterface = \"vcan0\"\nnode_ids = [1, 2]\ncoil_nodes = [1, 2]\nwatchdog_cycels = 3\n");
  EXPECT_NE(e.find("watchdog_cycels"), std::string::npos) << e;
}

TEST(firmware_can_Config, WatchdogCyclesRangeIsEnforced) {
  const std::string e =
      refusal("[can]\ninterface = \"vcan0\"\nnode_ids = [1, 2]\ncoil_nodes = [1, 2]\nwatchdog_cycles = 0\n");
  EXPECT_NE(e.find("can.watchdog_cycles"), std::string::npos) << e;
}

}  // namespace
