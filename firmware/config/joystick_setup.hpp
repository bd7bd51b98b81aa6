// The [joystick] section: where the operator's commands come from.
//
//   source = "evdev"     the operator's joystick, a Linux evdev node (drivers/input/): the board
//   source = "scripted"  [sim.joystick] plays the operator: the simulated HAL, and bench tests on the CAN HAL
//
// On the CAN HAL the section is required, so a bench configuration never arms coils from a script by
// default. The evdev mapping (axes, calibration, dead zone, inversion, deadman and reset buttons) is
// validated here with drivers::input::JoystickConfig::validate(); whether the device exists and gives a
// calibration is checked when it is opened, before anything is energized.
#pragma once

#include "drivers/input/joystick_config.hpp"
#include "firmware/config/config_reader.hpp"

#include <optional>
#include <string>

namespace ema::firmware {

struct ControllerConfig;

enum class JoystickSource { kScripted, kEvdev };

struct JoystickSetup {
  bool present = false;  ///< a [joystick] section was given
  JoystickSource source = JoystickSource::kScripted;
  drivers::input::JoystickConfig evdev;  ///< source = "evdev"
  std::string source_where;              ///< file:line of joystick.source, for errors found later
};

/// Reads [joystick] into c.joystick. Needs [axes] and [hal] read first.
void read_joystick(std::optional<Section> s, ControllerConfig& c);

}  // namespace ema::firmware
