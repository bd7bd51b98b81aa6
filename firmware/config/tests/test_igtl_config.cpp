// [igtl] parsing: a working section loads with its transform, and each bad value is refused naming the
// file, the key, the value and what is allowed.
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

/// The shipped HIL scenario with extra TOML (a [can] addition first, then tables).
class TempScenario {
 public:
  explicit TempScenario(const std::string& extra) {
    path_ = ::testing::TempDir() + "test_igtl_" + std::to_string(::getpid()) + ".toml";
    std::ofstream f(path_);
    f << "include = \"" << EMA_CONFIG_DIR << "/hil_feasible_eq29_1d.toml\"\n" << extra;
  }
  ~TempScenario() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

const std::string kSelect = "[can]\nposition_source = \"openigtlink\"\n";

std::string refusal(const std::string& extra) {
  TempScenario s(extra);
  return ema::testing::config_error(s.path());
}

#ifndef EMA_HAVE_IGTL
// A cross build has no OpenIGTLink (Debian's library is built for the host only): the source is refused.
TEST(firmware_igtl_Config, ThisBuildRefusesTheSourceByName) {
  EXPECT_NE(refusal(kSelect + "[igtl]\n").find("this build has no OpenIGTLink"), std::string::npos);
}
#else
TEST(firmware_igtl_Config, ASectionLoadsWithItsRigidTransform) {
  // 90 degrees about z, then 10 mm along x in the coil frame (translation in metres).
  TempScenario s(kSelect + "[igtl]\nrole = \"client\"\nhost = \"192.168.1.20\"\nmessage = \"tdata\"\n"
                 "element = \"Robot\"\nallowed_peers = \"127.0.0.1, 10.0.0.7\"\n"
                 "tracker_to_coil = [[0, -1, 0, 0.01], [1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\n");
  const auto c = load_scenario(s.path());
  EXPECT_TRUE(c.can.position_igtl);
  EXPECT_FALSE(c.igtl.server);
  EXPECT_EQ(c.igtl.host, "192.168.1.20");
  ASSERT_EQ(c.igtl.allowed_peers.size(), 2U);
  EXPECT_EQ(c.igtl.allowed_peers[1], "10.0.0.7");
  // 5 mm along the tracker's x: 5e-3 m turned onto y, plus 0.01 m along x.
  const Eigen::Vector3d p = c.igtl.frame.apply(Eigen::Vector3d(5, 0, 0));
  EXPECT_NEAR(p.x(), 0.01, 1e-15);
  EXPECT_NEAR(p.y(), 5e-3, 1e-15);
  // Default: the estimator's frame rate is the rate asked of a server.
  EXPECT_EQ(c.igtl.stream_rate_hz, c.kalman.measurement_rate_hz);
}

TEST(firmware_igtl_Config, ANonRigidTransformIsRefusedByName) {
  const std::string e = refusal(kSelect + "[igtl]\ntracker_to_coil = [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\n");
  EXPECT_NE(e.find("igtl.tracker_to_coil"), std::string::npos) << e;
  EXPECT_NE(e.find("not orthonormal"), std::string::npos) << e;
  const std::string m = refusal(kSelect + "[igtl]\ntracker_to_coil = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, -1, 0], [0, 0, 0, 1]]\n");
  EXPECT_NE(m.find("reflection"), std::string::npos) << m;
}

TEST(firmware_igtl_Config, BadAddressesAndRatesAreRefusedByName) {
  const std::string b = refusal(kSelect + "[igtl]\nbind = \"eth0\"\n");
  EXPECT_NE(b.find("igtl.bind = \"eth0\": not an IPv4 address"), std::string::npos) << b;
  const std::string p = refusal(kSelect + "[igtl]\nallowed_peers = \"127.0.0.1, slicer\"\n");
  EXPECT_NE(p.find("'slicer' is not an IPv4 address"), std::string::npos) << p;
  // 100 Hz tracker: a limit below 150 Hz would drop its own frames.
  const std::string r = refusal(kSelect + "[igtl]\nmax_message_rate_hz = 120\n");
  EXPECT_NE(r.find("igtl.max_message_rate_hz = 120"), std::string::npos) << r;
  const std::string el = refusal(kSelect + "[igtl]\nelement = \"Robot\"\n");
  EXPECT_NE(el.find("only TDATA has elements"), std::string::npos) << el;
}

TEST(firmware_igtl_Config, TheSectionAndTheSourceGoTogether) {
  EXPECT_NE(refusal(kSelect).find("needs an [igtl] section"), std::string::npos);
  EXPECT_NE(refusal("[igtl]\nport = 18944\n").find("the section would do nothing"), std::string::npos);
  EXPECT_NE(refusal("[can]\nposition_clock = \"ntp\"\n").find("can.position_clock = \"ntp\""), std::string::npos);
}

#endif

// [can] position_min_delay_s: what the datagrams' clock estimate is told of the tracker's delay.
TEST(firmware_udp_Config, TheKnownMinimumDelayGoesWithTheEstimatedClockOnly) {
  TempScenario ok("[can]\nposition_clock = \"estimated\"\nposition_min_delay_s = 0.01\n");
  EXPECT_DOUBLE_EQ(load_scenario(ok.path()).can.position_min_delay_s, 0.01);
  const std::string same = refusal("[can]\nposition_min_delay_s = 0.01\n");
  EXPECT_NE(same.find("can.position_min_delay_s = 0.01: only with position_clock = \"estimated\""), std::string::npos)
      << same;
  const std::string range = refusal("[can]\nposition_clock = \"estimated\"\nposition_min_delay_s = 2\n");
  EXPECT_NE(range.find("can.position_min_delay_s = 2"), std::string::npos) << range;
}

}  // namespace
