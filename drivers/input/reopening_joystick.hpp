// The operator's evdev joystick, opened again by path after a hard loss (unplug, end of stream, read
// error), so a re-plugged device comes back without a restart of the controller.
//
// The real-time side (read()) never opens, closes, allocates or waits: a worker thread (SCHED_OTHER)
// opens the device again and builds a complete EvdevJoystick for it, the loop swaps it in with one atomic
// handshake, and the worker closes and frees the lost one. A deadman held when the new device is opened
// reads released until it is pressed again (EvdevJoystick), so a re-plugged stick with its button down
// does not resume motion by itself; the loop stays in hold until the operator presses it.
#pragma once

#include "drivers/input/evdev_joystick.hpp"
#include "drivers/input/joystick_config.hpp"
#include "hal/clock.hpp"
#include "hal/joystick.hpp"

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>

namespace ema::drivers::input {

class ReopeningJoystick final : public hal::Joystick {
 public:
  /// Opens cfg.device at once, with EvdevJoystick's errors (a missing device at start-up is an error,
  /// not something to wait for); then tries to open it again every retry_ns after each hard loss.
  ReopeningJoystick(const JoystickConfig& cfg, const hal::Clock& clock, std::int64_t retry_ns);
  ~ReopeningJoystick() override;
  ReopeningJoystick(const ReopeningJoystick&) = delete;
  ReopeningJoystick& operator=(const ReopeningJoystick&) = delete;

  /// Called every cycle from the real-time thread: the current device's state; after a hard loss,
  /// connected = false until the worker has opened the device again, then the new device's state.
  hal::JoystickState read() override;

  /// The device in use. Read it from the loop thread, or after the loop has stopped.
  const EvdevJoystick& device() const { return *active_; }
  /// Times a lost device was replaced by a newly opened one.
  std::uint64_t reopens() const { return reopens_.load(std::memory_order_relaxed); }
  /// Attempts to open the device again that failed (it was not there, or refused).
  std::uint64_t failed_attempts() const { return failed_.load(std::memory_order_relaxed); }

 private:
  /// The handshake between the loop and the worker over spare_.
  enum Handoff : int {
    kIdle,     ///< nothing to do; spare_ empty
    kWanted,   ///< the loop lost its device: the worker opens it again into spare_
    kReady,    ///< spare_ holds a newly opened device: the loop swaps it in
    kRetired,  ///< the loop swapped: spare_ holds the lost device, for the worker to close and free
  };

  void work();

  JoystickConfig cfg_;
  const hal::Clock& clock_;
  std::int64_t retry_ns_;
  std::unique_ptr<EvdevJoystick> active_;  ///< the loop's
  std::unique_ptr<EvdevJoystick> spare_;   ///< the worker's, except between kReady and the swap
  std::atomic<int> handoff_{kIdle};
  std::atomic<std::uint64_t> reopens_{0};
  std::atomic<std::uint64_t> failed_{0};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;  ///< under mutex_
  std::thread worker_;
};

}  // namespace ema::drivers::input
