#include "drivers/input/event_decoder.hpp"

#include <cmath>
#include <limits>

namespace ema::drivers::input {

double normalise(const AxisCalibration& c, std::int32_t raw) noexcept {
  if (c.code < 0) return 0.0;
  // 64-bit differences: raw - center cannot overflow whatever the device reports.
  const std::int64_t d = static_cast<std::int64_t>(raw) - c.center;
  const std::int64_t half = d >= 0 ? static_cast<std::int64_t>(c.max) - c.center
                                   : static_cast<std::int64_t>(c.center) - c.min;
  if (half <= 0) return 0.0;
  double x = static_cast<double>(d) / static_cast<double>(half);
  if (x > 1.0) x = 1.0;
  if (x < -1.0) x = -1.0;
  const double a = std::fabs(x);
  const double dz = c.dead_zone >= 0.0 && c.dead_zone < 1.0 ? c.dead_zone : 0.0;
  double y = a <= dz ? 0.0 : (a - dz) / (1.0 - dz);
  if (y > 1.0) y = 1.0;
  if (x < 0.0) y = -y;
  return c.invert ? -y : y;
}

std::int64_t event_time_ns(const input_event& ev) noexcept {
  // A device (or a corrupted stream) may report any sec/usec: checked arithmetic, saturating.
  const auto s = static_cast<std::int64_t>(ev.input_event_sec);
  const auto us = static_cast<std::int64_t>(ev.input_event_usec);
  std::int64_t s_ns = 0;
  std::int64_t us_ns = 0;
  std::int64_t t = 0;
  if (__builtin_mul_overflow(s, std::int64_t{1'000'000'000}, &s_ns) ||
      __builtin_mul_overflow(us, std::int64_t{1'000}, &us_ns) || __builtin_add_overflow(s_ns, us_ns, &t))
    return (s < 0 || (s == 0 && us < 0)) ? std::numeric_limits<std::int64_t>::min()
                                         : std::numeric_limits<std::int64_t>::max();
  return t;
}

JoystickDecoder::JoystickDecoder(const DecoderConfig& cfg) : cfg_(cfg) {
  for (std::size_t k = 0; k < raw_.size(); ++k) raw_[k] = pending_raw_[k] = cfg_.axes[k].center;
}

bool JoystickDecoder::feed(const input_event& ev) noexcept {
  ++events_;
  if (ev.type == EV_SYN) {
    if (ev.code == SYN_DROPPED) {
      ++drops_;
      dropping_ = true;
      deadman_lost_ = true;
      needs_resync_ = true;
      return false;
    }
    if (ev.code != SYN_REPORT) return false;
    if (dropping_) {
      // The frame after a drop is incomplete: throw it away, start again from the committed state.
      dropping_ = false;
      pending_raw_ = raw_;
      pending_deadman_ = state_.deadman;
      pending_reset_ = state_.reset;
      return false;
    }
    commit(event_time_ns(ev));
    return true;
  }
  if (dropping_) return false;
  if (ev.type == EV_KEY) {
    // 1 press, 2 autorepeat (still held), 0 release.
    const bool down = ev.value != 0;
    if (ev.code == cfg_.deadman_code) {
      pending_deadman_ = down;
      if (ev.value == 1) deadman_lost_ = false;  // a fresh press is the truth again
    } else if (cfg_.reset_code >= 0 && ev.code == cfg_.reset_code) {
      pending_reset_ = down;
    }
  } else if (ev.type == EV_ABS) {
    for (std::size_t k = 0; k < cfg_.axes.size(); ++k)
      if (cfg_.axes[k].code >= 0 && ev.code == cfg_.axes[k].code) pending_raw_[k] = ev.value;
  }
  return false;
}

void JoystickDecoder::commit(std::int64_t t_ns) noexcept {
  raw_ = pending_raw_;
  for (std::size_t k = 0; k < raw_.size(); ++k) state_.deflection[k] = normalise(cfg_.axes[k], raw_[k]);
  state_.deadman = pending_deadman_ && !deadman_lost_;
  state_.reset = pending_reset_;
  state_.timestamp_ns = t_ns;
  ++frames_;
}

void JoystickDecoder::install(bool deadman, bool reset, const std::array<std::int32_t, 3>& abs_raw,
                              bool deadman_lost) noexcept {
  pending_raw_ = abs_raw;
  pending_deadman_ = deadman;
  pending_reset_ = reset;
  deadman_lost_ = deadman_lost;
  needs_resync_ = false;
  commit(state_.timestamp_ns);
}

void JoystickDecoder::resync(bool deadman, bool reset, const std::array<std::int32_t, 3>& abs_raw) noexcept {
  install(deadman, reset, abs_raw, false);
}

void JoystickDecoder::start(bool deadman, bool reset, const std::array<std::int32_t, 3>& abs_raw) noexcept {
  held_at_start_ = deadman;
  install(deadman, reset, abs_raw, deadman);  // held: released until a fresh press, which follows its release
}

}  // namespace ema::drivers::input
