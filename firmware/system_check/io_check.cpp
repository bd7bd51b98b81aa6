#include "firmware/system_check/io_check.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <linux/input.h>
#include <netinet/in.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace ema::firmware::system_check {

CheckLine check_joystick(const JoystickSetup& j) {
  CheckLine l;
  l.name = "joystick";
  if (j.source == JoystickSource::kScripted) {
    l.outcome = Outcome::kWarn;
    l.found = "joystick.source = \"scripted\": [sim.joystick] plays the operator, the coils arm without a person "
              "at the stick";
    l.expected = "an operator's evdev device (bench tests only script the operator)";
    l.fix = "[joystick] source = \"evdev\", device = \"/dev/input/by-id/...-event-joystick\"";
    return l;
  }
  const std::string& dev = j.evdev.device;
  l.expected = dev + " readable, an evdev device (joystick.device)";
  const int fd = ::open(dev.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    l.outcome = Outcome::kFail;
    l.found = dev + ": " + std::strerror(err);
    l.fix = err == ENOENT ? "plug the joystick in, or joystick.device = its path (ls /dev/input/by-id/)"
                          : "give the service's user read access (the group input, or a udev rule for the device)";
    return l;
  }
  struct stat st{};
  const bool fifo = ::fstat(fd, &st) == 0 && S_ISFIFO(st.st_mode);
  int version = 0;
  const bool evdev = !fifo && ::ioctl(fd, EVIOCGVERSION, &version) == 0;
  ::close(fd);
  if (evdev) {
    l.found = dev + " readable, evdev " + std::to_string(version >> 16) + "." + std::to_string((version >> 8) & 0xff) +
              "." + std::to_string(version & 0xff);
  } else if (fifo) {
    l.outcome = Outcome::kWarn;
    l.found = dev + " readable, a FIFO: a replayed event stream, not a device";
    l.fix = "joystick.device = the operator's device (/dev/input/by-id/...-event-joystick)";
  } else {
    l.outcome = Outcome::kFail;
    l.found = dev + " readable, but not an evdev device (EVIOCGVERSION refused)";
    l.fix = "joystick.device = an event device (/dev/input/by-id/...-event-joystick, not ...-joystick)";
  }
  return l;
}

CheckLine check_position_port(const std::string& bind_address, std::uint16_t port) {
  CheckLine l;
  l.name = "position port";
  const std::string where = bind_address + ":" + std::to_string(port);
  l.expected = "UDP " + where + " free to bind (can.position_bind, can.position_port)";
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  if (::inet_pton(AF_INET, bind_address.c_str(), &addr.sin_addr) != 1) {
    l.outcome = Outcome::kFail;
    l.found = "'" + bind_address + "' is not an IPv4 address";
    l.fix = "can.position_bind = an IPv4 address of this board";
    return l;
  }
  const int s = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  const int rc = s < 0 ? -1 : ::bind(s, reinterpret_cast<const sockaddr*>(&addr), sizeof addr);
  const int err = errno;
  if (s >= 0) ::close(s);
  if (rc == 0) {
    l.found = "UDP " + where + " free";
    return l;
  }
  l.outcome = Outcome::kFail;
  l.found = "UDP " + where + ": " + std::strerror(err);
  l.fix = err == EADDRINUSE ? "stop what holds it (ss -ulpn 'sport = :" + std::to_string(port) +
                                  "'), or can.position_port = a free port the tracker sends to"
                            : "can.position_bind = an address of this board (ip -4 addr)";
  return l;
}

}  // namespace ema::firmware::system_check
