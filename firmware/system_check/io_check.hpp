// Pre-flight: the operator's joystick device of [joystick] and the UDP port of the position stream.
#pragma once

#include "firmware/config/joystick_setup.hpp"
#include "firmware/system_check/check_line.hpp"

#include <cstdint>
#include <string>

namespace ema::firmware::system_check {

/// source = "evdev": the device opens for reading (as the controller opens it: O_RDONLY | O_NONBLOCK) and
/// answers EVIOCGVERSION, so it is an evdev node; a FIFO (a replayed stream) opens but is no device:
/// warn. source = "scripted": [sim.joystick] plays the operator, the coils arm without a person: warn.
CheckLine check_joystick(const JoystickSetup& j);

/// The position stream's address and port bind as the controller binds them (UDP, IPv4): in use by
/// another socket, or an address this host does not have, fails.
CheckLine check_position_port(const std::string& bind_address, std::uint16_t port);

}  // namespace ema::firmware::system_check
