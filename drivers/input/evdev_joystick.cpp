#include "drivers/input/evdev_joystick.hpp"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <ctime>
#include <stdexcept>

namespace ema::drivers::input {
namespace {

// Bounded work per cycle: 8 reads of 64 events is far beyond what a joystick produces in 1 ms.
constexpr int kMaxReadsPerCycle = 8;

std::string axis_field(std::size_t k) { return "joystick.axes[" + std::to_string(k) + "]"; }

bool key_down(const unsigned char* bits, int code) {
  return code >= 0 && (bits[static_cast<unsigned>(code) / CHAR_BIT] >> (static_cast<unsigned>(code) % CHAR_BIT)) & 1u;
}

}  // namespace

const char* to_string(Disconnect d) {
  switch (d) {
    case Disconnect::kNone: return "connected";
    case Disconnect::kNoDevice: return "device removed (ENODEV)";
    case Disconnect::kEndOfFile: return "end of stream";
    case Disconnect::kReadError: return "read error";
    case Disconnect::kSilence: return "no events within the timeout";
  }
  return "?";
}

EvdevJoystick::EvdevJoystick(const JoystickConfig& cfg, const hal::Clock& clock)
    : name_(cfg.device), clock_(clock), decoder_(DecoderConfig{}) {
  if (const auto err = cfg.validate()) throw std::runtime_error("joystick configuration: " + err->message());
  fd_ = ::open(cfg.device.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw std::runtime_error("cannot open joystick " + cfg.device + ": " + std::strerror(errno));
  init(cfg);
}

EvdevJoystick::EvdevJoystick(int fd, const JoystickConfig& cfg, const hal::Clock& clock)
    : fd_(fd), name_(cfg.device), clock_(clock), decoder_(DecoderConfig{}) {
  if (const auto err = cfg.validate()) {
    ::close(fd_);
    throw std::runtime_error("joystick configuration: " + err->message());
  }
  const int flags = ::fcntl(fd_, F_GETFL);
  if (flags < 0 || ::fcntl(fd_, F_SETFL, flags | O_NONBLOCK) != 0) {
    const int e = errno;
    ::close(fd_);
    throw std::runtime_error("joystick " + name_ + ": cannot make the descriptor non-blocking: " + std::strerror(e));
  }
  init(cfg);
}

void EvdevJoystick::init(const JoystickConfig& cfg) {
  silence_timeout_ns_ = cfg.silence_timeout_ns;
  int version = 0;
  evdev_ = ::ioctl(fd_, EVIOCGVERSION, &version) == 0;
  if (evdev_) {
    // Event times on the controller's clock rather than wall time (which NTP may step).
    int clk = CLOCK_MONOTONIC;
    (void)::ioctl(fd_, EVIOCSCLOCKID, &clk);
  }
  DecoderConfig dc;
  dc.deadman_code = cfg.deadman_code;
  dc.reset_code = cfg.reset_code;
  for (std::size_t k = 0; k < cfg.axes.size(); ++k) {
    const AxisConfig& a = cfg.axes[k];
    AxisCalibration& c = dc.axes[k];
    c.code = a.code;
    c.dead_zone = a.dead_zone;
    c.invert = a.invert;
    if (a.code < 0) continue;
    input_absinfo info{};
    const bool from_device = evdev_ && cfg.use_device_calibration &&
                             ::ioctl(fd_, EVIOCGABS(static_cast<unsigned>(a.code)), &info) == 0 &&
                             info.minimum < info.maximum;
    if (from_device) {
      c.min = info.minimum;
      c.max = info.maximum;
    } else if (a.min && a.max) {
      c.min = *a.min;
      c.max = *a.max;
    } else {
      ::close(fd_);
      fd_ = -1;
      throw std::runtime_error(axis_field(k) + ".min/max: not configured, and " + name_ +
                               (evdev_ ? " reports no usable range for ABS code " + std::to_string(a.code)
                                       : " is not an evdev device (no EVIOCGABS)"));
    }
    c.center = a.center ? *a.center : static_cast<std::int32_t>((static_cast<std::int64_t>(c.min) + c.max) / 2);
    if (!(c.min < c.center && c.center < c.max)) {
      ::close(fd_);
      fd_ = -1;
      throw std::runtime_error(axis_field(k) + ".center = " + std::to_string(c.center) + ": allowed strictly between " +
                               std::to_string(c.min) + " and " + std::to_string(c.max) + " (the device's range)");
    }
  }
  decoder_ = JoystickDecoder(dc);
  // Start from the device's true state, except a deadman held at start-up: released until pressed again.
  // A pipe cannot be asked: its deadman counts only from a press, so a controller restarted on a stick
  // still held does not arm from what follows (an autorepeat).
  if (evdev_) {
    resync_from_device(true);
  } else {
    decoder_.start_unknown();
  }
  last_event_ns_ = clock_.now_ns();
}

EvdevJoystick::~EvdevJoystick() {
  if (fd_ >= 0) ::close(fd_);
}

void EvdevJoystick::disconnect(Disconnect why) {
  reason_ = why;
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void EvdevJoystick::resync_from_device(bool at_open) {
  std::array<unsigned char, KEY_MAX / CHAR_BIT + 1> keys{};
  if (::ioctl(fd_, EVIOCGKEY(keys.size()), keys.data()) < 0) return;
  std::array<std::int32_t, 3> raw{};
  const DecoderConfig& dc = decoder_.config();
  for (std::size_t k = 0; k < raw.size(); ++k) {
    raw[k] = dc.axes[k].center;
    input_absinfo info{};
    if (dc.axes[k].code >= 0 && ::ioctl(fd_, EVIOCGABS(static_cast<unsigned>(dc.axes[k].code)), &info) == 0)
      raw[k] = info.value;
  }
  const bool deadman = key_down(keys.data(), dc.deadman_code), reset = key_down(keys.data(), dc.reset_code);
  if (at_open) {
    decoder_.start(deadman, reset, raw);
    return;
  }
  decoder_.resync(deadman, reset, raw);
  ++resyncs_;
}

hal::JoystickState EvdevJoystick::read() {
  if (fd_ >= 0) {
    const auto on_event = [this](const input_event& ev) { decoder_.feed(ev); };
    for (int i = 0; i < kMaxReadsPerCycle; ++i) {
      const ssize_t n = ::read(fd_, buf_.data(), sizeof buf_);
      if (n > 0) {
        framer_.push(reinterpret_cast<const unsigned char*>(buf_.data()), static_cast<std::size_t>(n), on_event);
        last_event_ns_ = clock_.now_ns();
        if (static_cast<std::size_t>(n) < sizeof buf_) break;  // drained
        continue;
      }
      if (n == 0) {
        disconnect(Disconnect::kEndOfFile);
      } else if (errno == EINTR) {
        continue;
      } else if (errno != EAGAIN && errno != EWOULDBLOCK) {
        disconnect(errno == ENODEV ? Disconnect::kNoDevice : Disconnect::kReadError);
      }
      break;
    }
    if (fd_ >= 0 && evdev_ && decoder_.needs_resync()) resync_from_device(false);
  }
  if (fd_ >= 0) {
    const bool silent = silence_timeout_ns_ > 0 && clock_.now_ns() - last_event_ns_ > silence_timeout_ns_;
    if (silent) reason_ = Disconnect::kSilence;
    else if (reason_ == Disconnect::kSilence) reason_ = Disconnect::kNone;
  }

  hal::JoystickState s = decoder_.state();
  s.connected = reason_ == Disconnect::kNone;
  // On the loop's clock, as hal::JoystickState asks: an open device without error is live now (evdev is
  // silent while nothing changes, and its event times are on another clock). The loss of a device shows as
  // connected = false: at once on unplug, end of stream or error, after silence_timeout_ns when enabled.
  if (s.connected) s.timestamp_ns = clock_.now_ns();
  if (!s.connected) {
    s.deflection = {};
    s.deadman = false;
    s.reset = false;
  }
  return s;
}

InputCounters EvdevJoystick::counters() const {
  return InputCounters{decoder_.events(), decoder_.frames(), decoder_.drops(), resyncs_};
}

}  // namespace ema::drivers::input
