// hal::Joystick over Linux evdev: non-blocking reads of struct input_event from /dev/input/eventN.
#pragma once

#include "drivers/input/event_decoder.hpp"
#include "drivers/input/joystick_config.hpp"
#include "hal/clock.hpp"
#include "hal/joystick.hpp"

#include <array>
#include <cstdint>
#include <string>

namespace ema::drivers::input {

/// Why the joystick reads as disconnected.
enum class Disconnect : std::uint8_t {
  kNone = 0,
  kNoDevice,    ///< read() failed with ENODEV: the device was unplugged (latched)
  kEndOfFile,   ///< read() returned 0: the writer closed the stream (pipes, recordings; latched)
  kReadError,   ///< any other read() error (latched)
  kSilence,     ///< no event for silence_timeout_ns (clears when events come again)
};
const char* to_string(Disconnect d);

struct InputCounters {
  std::uint64_t events = 0;   ///< input_event records decoded
  std::uint64_t frames = 0;   ///< SYN_REPORT frames committed
  std::uint64_t drops = 0;    ///< SYN_DROPPED: the kernel's event buffer overflowed
  std::uint64_t resyncs = 0;  ///< state re-read from the device after a drop
};

/// The operator's joystick. While disconnected, read() reports connected = false, no deflection and the
/// deadman and reset released. A hard disconnect (unplug, end of stream, read error) is latched: the
/// device is closed and the object stays disconnected; reopening is start-up work for a new object.
class EvdevJoystick final : public hal::Joystick {
 public:
  /// Opens cfg.device (O_RDONLY | O_NONBLOCK). Throws std::runtime_error naming the device, or the
  /// configuration field when an axis has neither device nor configured calibration, or the invalid value.
  EvdevJoystick(const JoystickConfig& cfg, const hal::Clock& clock);
  /// Takes ownership of fd: an evdev node or, in tests, the read end of a pipe carrying recorded
  /// events. cfg.device only names it in messages. Same errors as above.
  EvdevJoystick(int fd, const JoystickConfig& cfg, const hal::Clock& clock);
  ~EvdevJoystick() override;
  EvdevJoystick(const EvdevJoystick&) = delete;
  EvdevJoystick& operator=(const EvdevJoystick&) = delete;

  /// Drains the pending events (a bounded number of non-blocking read() calls) and returns the state.
  /// Called every cycle from the real-time thread; never blocks, never allocates.
  hal::JoystickState read() override;

  Disconnect disconnect_reason() const { return reason_; }
  InputCounters counters() const;
  /// True when the fd answered the evdev ioctls (calibration and resync come from the device).
  bool is_evdev() const { return evdev_; }
  /// The calibration in use, per controlled axis (device's or configured).
  const DecoderConfig& calibration() const { return decoder_.config(); }
  /// The deadman was held when the device was opened: it reads released until pressed again.
  bool deadman_held_at_open() const { return decoder_.deadman_held_at_start(); }

 private:
  void init(const JoystickConfig& cfg);
  void disconnect(Disconnect why);
  /// Reads the device's state (EVIOCGKEY, EVIOCGABS) into the decoder: at open (start) or after a drop.
  void resync_from_device(bool at_open);

  int fd_ = -1;
  std::string name_;
  const hal::Clock& clock_;
  std::int64_t silence_timeout_ns_ = 0;
  bool evdev_ = false;
  Disconnect reason_ = Disconnect::kNone;
  std::int64_t last_event_ns_ = 0;  ///< [ns] controller clock when the last bytes arrived
  std::uint64_t resyncs_ = 0;
  JoystickDecoder decoder_;
  EventFramer framer_;
  std::array<input_event, 64> buf_{};
};

}  // namespace ema::drivers::input
