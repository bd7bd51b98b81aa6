// The operator in simulation: a script of time-stamped deflections and buttons.
//
// Calling context: the methods below run on the loop's real-time thread, once per cycle unless their
// comment says otherwise, and never block or allocate; constructors and reset() run at start-up.
#pragma once

#include "hal/clock.hpp"
#include "hal/joystick.hpp"
#include "sim_hal/fault_window.hpp"

#include <array>
#include <cstddef>
#include <limits>

namespace ema::sim {

/// One line of a joystick script: from t_s on, the stick stands at deflection with these buttons.
struct JoystickKeyframe {
  double t_s = 0.0;
  std::array<double, 3> deflection{};
  bool deadman = false;
  bool reset = false;
};

/// Piecewise-constant playback of a script; the script is fixed at start (at most kMaxKeyframes lines).
class ScriptedJoystick final : public hal::Joystick {
 public:
  static constexpr std::size_t kMaxKeyframes = 256;

  /// disconnect_after_s: fault injection, the device goes silent (no events, not connected) from then on,
  /// up to disconnect_until_s (sim_hal/fault_window.hpp), when the script plays on.
  ScriptedJoystick(const hal::Clock& clock, const JoystickKeyframe* frames, std::size_t count,
                   double disconnect_after_s = std::numeric_limits<double>::infinity(),
                   double disconnect_until_s = std::numeric_limits<double>::infinity())
      : clock_(clock),
        count_(count < kMaxKeyframes ? count : kMaxKeyframes),
        disconnect_after_s_(disconnect_after_s),
        disconnect_until_s_(disconnect_until_s) {
    for (std::size_t i = 0; i < count_; ++i) frames_[i] = frames[i];
  }

  hal::JoystickState read() override {
    const double t_s = static_cast<double>(clock_.now_ns()) * 1e-9;
    while (next_ < count_ && frames_[next_].t_s <= t_s) ++next_;
    hal::JoystickState s;
    if (fault_active(t_s, disconnect_after_s_, disconnect_until_s_)) {
      s.timestamp_ns = static_cast<std::int64_t>(disconnect_after_s_ * 1e9);  // the last event
      return s;
    }
    s.connected = true;
    s.timestamp_ns = clock_.now_ns();
    if (next_ == 0) return s;  // before the first line: centred, no buttons
    const JoystickKeyframe& f = frames_[next_ - 1];
    s.deflection = f.deflection;
    s.deadman = f.deadman;
    s.reset = f.reset;
    return s;
  }

 private:
  const hal::Clock& clock_;
  std::array<JoystickKeyframe, kMaxKeyframes> frames_{};
  std::size_t count_;
  std::size_t next_ = 0;
  double disconnect_after_s_;
  double disconnect_until_s_;
};

}  // namespace ema::sim
