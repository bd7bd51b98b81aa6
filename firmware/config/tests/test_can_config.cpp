// [can] parsing: the shipped HIL scenario loads, and bad values are refused naming file, key and value.
#include "firmware/sim/scenario.hpp"
#include "firmware/config/config_reader.hpp"
#include "tests/support/config_error.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <sys/stat.h>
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

// The position stream's settings ([can] position_key_file, position_allow, position_max_age_s,
// docs/position-datagram.md) on a valid link.
const std::string kLink = "[can]\ninterface = \"vcan0\"\nnode_ids = [1, 2]\ncoil_nodes = [1, 2]\n";

// A 32-byte key file of the given mode beside the temporary scenario; its name relative to that folder.
std::string key_file(const std::string& name, mode_t mode, std::size_t bytes = 32) {
  const std::string file = "test_can_key_" + std::to_string(::getpid()) + "_" + name;
  const std::string path = ::testing::TempDir() + file;
  std::remove(path.c_str());
  {
    std::ofstream f(path, std::ios::binary);
    for (std::size_t i = 0; i < bytes; ++i) f.put(static_cast<char>(i));
  }
  ::chmod(path.c_str(), mode);
  return file;
}

TEST(firmware_can_Config, KeyFileRelativeToTheConfigurationIsRead) {
  TempScenario s(kLink + "position_key_file = \"" + key_file("ok", 0600) + "\"\nposition_bind = \"0.0.0.0\"\n" +
                 "position_allow = \"127.0.0.1, 10.0.0.7\"\nposition_max_age_s = 0.5\n");
  const auto c = load_scenario(s.path());
  ASSERT_TRUE(c.can.position_key);  // with a key the stream may be received on any address
  EXPECT_EQ(c.can.position_allow.size(), 2U);
  EXPECT_EQ(c.can.position_max_age_s, 0.5);
}

TEST(firmware_can_Config, MissingKeyFileIsRefusedNamingTheKeyAndTheFile) {
  const std::string e = refusal(kLink + "position_key_file = \"no_such.key\"\n");
  EXPECT_NE(e.find("can.position_key_file = \"no_such.key\""), std::string::npos) << e;
  EXPECT_NE(e.find(::testing::TempDir() + "no_such.key: not found"), std::string::npos) << e;
}

TEST(firmware_can_Config, ShortKeyFileIsRefusedWithItsLength) {
  const std::string e = refusal(kLink + "position_key_file = \"" + key_file("short", 0600, 31) + "\"\n");
  EXPECT_NE(e.find("can.position_key_file"), std::string::npos) << e;
  EXPECT_NE(e.find("31 bytes; a key file holds exactly 32 bytes"), std::string::npos) << e;
}

TEST(firmware_can_Config, KeyFileOfMode0644IsRefusedWithItsMode) {
  const std::string e = refusal(kLink + "position_key_file = \"" + key_file("open", 0644) + "\"\n");
  EXPECT_NE(e.find("can.position_key_file"), std::string::npos) << e;
  EXPECT_NE(e.find("mode 0644: open to group or others; allowed 0600 or 0400"), std::string::npos) << e;
}

TEST(firmware_can_Config, NonLoopbackBindWithoutAKeyIsRefusedNamingBothKeys) {
  const std::string e = refusal(kLink + "position_bind = \"192.168.1.20\"\n");
  EXPECT_NE(e.find("can.position_bind = \"192.168.1.20\": not a loopback address"), std::string::npos) << e;
  EXPECT_NE(e.find("can.position_key_file"), std::string::npos) << e;
  // Any 127.0.0.0/8 address is loopback.
  EXPECT_EQ(refusal(kLink + "position_bind = \"127.0.0.2\"\n"), "");
}

TEST(firmware_can_Config, BadAllowListAndWindowAreRefusedByName) {
  std::string e = refusal(kLink + "position_allow = \"127.0.0.1, tracker\"\n");
  EXPECT_NE(e.find("can.position_allow"), std::string::npos) << e;
  EXPECT_NE(e.find("'tracker' is not an IPv4 address"), std::string::npos) << e;
  e = refusal(kLink + "position_max_age_s = 0\n");
  EXPECT_NE(e.find("can.position_max_age_s = 0: out of range, allowed [0.001, 60]"), std::string::npos) << e;
}

}  // namespace
