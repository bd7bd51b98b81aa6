// Pure decoding of evdev events into a calibrated joystick state: no I/O, fed one input_event at a time,
// so recorded streams, pipes and the fuzzer exercise exactly what the device path runs.
#pragma once

#include "hal/joystick.hpp"

#include <linux/input.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace ema::drivers::input {

/// Resolved calibration of one controlled axis.
struct AxisCalibration {
  int code = -1;             ///< ABS_* code; -1: unused (deflection stays 0)
  std::int32_t min = -1;     ///< [counts]
  std::int32_t max = 1;      ///< [counts]
  std::int32_t center = 0;   ///< [counts] reads as 0
  double dead_zone = 0.0;    ///< [1] fraction of each half-range reading as 0
  bool invert = false;
};

struct DecoderConfig {
  std::array<AxisCalibration, 3> axes{};
  int deadman_code = BTN_TRIGGER;
  int reset_code = BTN_THUMB;  ///< -1: none
};

/// Raw count to deflection in [-1, 1]: each side of center scaled by its own half-range (a stick whose
/// center is not mid-range still reaches +-1), the dead zone removed and the rest rescaled so the output
/// is continuous at its edge, then inverted if configured. Pure.
double normalise(const AxisCalibration& c, std::int32_t raw) noexcept;

/// [ns] Timestamp of an event (its clock is the device's: CLOCK_MONOTONIC once EVIOCSCLOCKID set it).
/// Saturates instead of overflowing on absurd times.
std::int64_t event_time_ns(const input_event& ev) noexcept;

/// Turns the event stream into JoystickState. Changes inside a frame take effect together at its
/// SYN_REPORT. After SYN_DROPPED (the kernel's buffer overflowed) everything up to the next SYN_REPORT is
/// discarded and the deadman reads released until it is pressed again or resync() is given the truth:
/// a lost release must never leave the deadman held.
class JoystickDecoder {
 public:
  explicit JoystickDecoder(const DecoderConfig& cfg);

  /// Decodes one event; true when it completed a frame. Never allocates or blocks.
  bool feed(const input_event& ev) noexcept;

  /// The state after the last complete frame. `connected` is left to the device layer.
  const hal::JoystickState& state() const noexcept { return state_; }

  /// True after SYN_DROPPED until resync(): the device layer should read the truth (EVIOCGKEY/EVIOCGABS).
  bool needs_resync() const noexcept { return needs_resync_; }
  /// Replaces the state with values read from the device. abs_raw[k] is the raw value of axes[k].
  void resync(bool deadman, bool reset, const std::array<std::int32_t, 3>& abs_raw) noexcept;
  /// The device's state when it is opened, as resync(), except that a deadman already held reads released
  /// until it is pressed again (after its release): a button held through start-up, stuck or taped down
  /// never arms the coils by itself, as with an enabling device.
  void start(bool deadman, bool reset, const std::array<std::int32_t, 3>& abs_raw) noexcept;
  /// For a source that cannot be asked for its state (a pipe: no EVIOCGKEY), instead of start(): the
  /// deadman may be held already, so it reads released until a press (value 1) arrives, as after start()
  /// with a held deadman; an autorepeat (value 2) is no press.
  void start_unknown() noexcept { deadman_lost_ = true; }
  /// The deadman was held when start() read the device.
  bool deadman_held_at_start() const noexcept { return held_at_start_; }

  std::uint64_t events() const noexcept { return events_; }
  std::uint64_t frames() const noexcept { return frames_; }
  std::uint64_t drops() const noexcept { return drops_; }  ///< SYN_DROPPED seen
  const DecoderConfig& config() const noexcept { return cfg_; }

 private:
  void commit(std::int64_t t_ns) noexcept;
  /// The device's state as the committed frame; deadman_lost: the deadman reads released until pressed.
  void install(bool deadman, bool reset, const std::array<std::int32_t, 3>& abs_raw, bool deadman_lost) noexcept;

  DecoderConfig cfg_;
  hal::JoystickState state_;
  std::array<std::int32_t, 3> raw_{};  ///< [counts] committed raw axis values
  std::array<std::int32_t, 3> pending_raw_{};
  bool pending_deadman_ = false;
  bool pending_reset_ = false;
  bool dropping_ = false;      ///< inside the frame after SYN_DROPPED
  bool deadman_lost_ = false;  ///< a deadman change may have been lost: read released until pressed
  bool needs_resync_ = false;
  bool held_at_start_ = false;
  std::uint64_t events_ = 0;
  std::uint64_t frames_ = 0;
  std::uint64_t drops_ = 0;
};

/// Reassembles input_event records from a byte stream (a pipe may split them). Pure.
class EventFramer {
 public:
  /// Feeds n bytes; calls on_event(const input_event&) for every complete record.
  template <typename F>
  void push(const unsigned char* data, std::size_t n, F&& on_event) {
    while (n > 0) {
      const std::size_t take = n < sizeof(input_event) - fill_ ? n : sizeof(input_event) - fill_;
      std::memcpy(buf_.data() + fill_, data, take);
      fill_ += take;
      data += take;
      n -= take;
      if (fill_ == sizeof(input_event)) {
        input_event ev;
        std::memcpy(&ev, buf_.data(), sizeof ev);
        fill_ = 0;
        on_event(static_cast<const input_event&>(ev));
      }
    }
  }
  /// Bytes of an incomplete record held back.
  std::size_t partial_bytes() const noexcept { return fill_; }

 private:
  std::array<unsigned char, sizeof(input_event)> buf_{};
  std::size_t fill_ = 0;
};

}  // namespace ema::drivers::input
