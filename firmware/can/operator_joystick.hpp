// The operator's joystick on the CAN HAL, as [joystick] configures it (firmware/config/joystick_setup.hpp).
#pragma once

#include "drivers/input/evdev_joystick.hpp"
#include "drivers/input/reopening_joystick.hpp"
#include "firmware/can/can_session.hpp"
#include "firmware/config/config.hpp"
#include "hal/clock.hpp"
#include "hal/joystick.hpp"

#include <memory>

namespace ema::firmware::can {

/// What the exit summary reports of the operator's evdev device; both null for a scripted operator.
struct EvdevView {
  const drivers::input::EvdevJoystick* latched = nullptr;        ///< reopen_period_s = 0
  const drivers::input::ReopeningJoystick* reopening = nullptr;  ///< opened again after a loss
  const drivers::input::EvdevJoystick* device() const { return reopening ? &reopening->device() : latched; }
};

/// The operator's joystick as [joystick] configures it: the evdev device (opened again after a loss unless
/// reopen_period_s = 0), or the scripted operator the executable supplies. Fills view. Start-up only;
/// throws std::runtime_error when a scripted operator is configured and none is supplied.
std::unique_ptr<hal::Joystick> make_joystick(const ControllerConfig& cfg, const CanRunOptions& options,
                                             const hal::Clock& clock, EvdevView& view);

}  // namespace ema::firmware::can
