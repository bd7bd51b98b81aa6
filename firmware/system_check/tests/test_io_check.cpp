#include "firmware/system_check/io_check.hpp"
#include "root_folder.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

namespace ema::firmware::system_check {
namespace {

JoystickSetup evdev_at(const std::string& path) {
  JoystickSetup j;
  j.present = true;
  j.source = JoystickSource::kEvdev;
  j.evdev.device = path;
  return j;
}

TEST(Joystick, MissingDeviceFailsNamingIt) {
  testing::RootFolder root;
  const CheckLine l = check_joystick(evdev_at(root.path() + "/event7"));
  EXPECT_EQ(l.outcome, Outcome::kFail);
  EXPECT_NE(l.found.find("No such file or directory"), std::string::npos) << l.found;
}

TEST(Joystick, FifoIsReadableButNoDevice) {
  testing::RootFolder root;
  const std::string fifo = root.path() + "/stick";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(check_joystick(evdev_at(fifo)).outcome, Outcome::kWarn);
}

TEST(Joystick, CharacterDeviceThatIsNotEvdevFails) {
  // /dev/null opens for reading but refuses EVIOCGVERSION (ENOTTY).
  const CheckLine l = check_joystick(evdev_at("/dev/null"));
  EXPECT_EQ(l.outcome, Outcome::kFail);
  EXPECT_NE(l.found.find("not an evdev device"), std::string::npos);
}

TEST(Joystick, ScriptedOperatorWarns) {
  JoystickSetup j;
  j.present = true;
  j.source = JoystickSource::kScripted;
  EXPECT_EQ(check_joystick(j).outcome, Outcome::kWarn);
}

// A UDP socket bound to 127.0.0.1 on a port the kernel picks; the port in port.
int bound_socket(std::uint16_t& port) {
  const int s = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  socklen_t len = sizeof a;
  ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  port = ntohs(a.sin_port);
  return s;
}

TEST(PositionPort, PortHeldByAnotherSocketFailsAndIsFreeOnceClosed) {
  std::uint16_t port = 0;
  const int s = bound_socket(port);
  const CheckLine held = check_position_port("127.0.0.1", port);
  EXPECT_EQ(held.outcome, Outcome::kFail);
  EXPECT_NE(held.found.find("Address already in use"), std::string::npos) << held.found;
  ::close(s);
  EXPECT_EQ(check_position_port("127.0.0.1", port).outcome, Outcome::kPass);
}

TEST(PositionPort, AddressNotOnThisHostFails) {
  // 192.0.2.1 is TEST-NET-1 (RFC 5737): documentation only, never a local address.
  const CheckLine l = check_position_port("192.0.2.1", 47000);
  EXPECT_EQ(l.outcome, Outcome::kFail);
  EXPECT_NE(l.fix.find("can.position_bind"), std::string::npos);
}

}  // namespace
}  // namespace ema::firmware::system_check
