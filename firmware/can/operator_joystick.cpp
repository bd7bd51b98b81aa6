#include "firmware/can/operator_joystick.hpp"

#include <cstdio>
#include <stdexcept>

namespace ema::firmware::can {

std::unique_ptr<hal::Joystick> make_joystick(const ControllerConfig& cfg, const CanRunOptions& options,
                                             const hal::Clock& clock, EvdevView& view) {
  view = EvdevView{};
  if (cfg.joystick.source == JoystickSource::kEvdev) {
    const drivers::input::JoystickConfig& jc = cfg.joystick.evdev;
    std::unique_ptr<hal::Joystick> js;
    if (jc.reopen_period_ns > 0) {
      auto r = std::make_unique<drivers::input::ReopeningJoystick>(jc, clock, jc.reopen_period_ns);
      view.reopening = r.get();
      js = std::move(r);
    } else {
      auto e = std::make_unique<drivers::input::EvdevJoystick>(jc, clock);
      view.latched = e.get();
      js = std::move(e);
    }
    if (view.device()->deadman_held_at_open())
      std::fprintf(stderr,
                   "ema-controller: warning: %s: the deadman (code %d) is held at start-up; it arms nothing until "
                   "it is released and pressed again\n",
                   cfg.joystick.evdev.device.c_str(), cfg.joystick.evdev.deadman_code);
    return js;
  }
  if (!options.scripted_operator)
    throw std::runtime_error(cfg.joystick.source_where + ": joystick.source = \"scripted\": no operator script");
  std::fprintf(stderr,
               "ema-controller: warning: joystick.source = \"scripted\": [sim.joystick] plays the operator; the "
               "coils arm without a person at the stick (bench tests only)\n");
  return options.scripted_operator(clock);
}

}  // namespace ema::firmware::can
