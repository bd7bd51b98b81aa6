#include "drivers/input/reopening_joystick.hpp"

#include <chrono>
#include <exception>
#include <utility>

namespace ema::drivers::input {
namespace {

bool hard_loss(Disconnect d) {
  return d == Disconnect::kNoDevice || d == Disconnect::kEndOfFile || d == Disconnect::kReadError;
}

}  // namespace

ReopeningJoystick::ReopeningJoystick(const JoystickConfig& cfg, const hal::Clock& clock, std::int64_t retry_ns)
    : cfg_(cfg), clock_(clock), retry_ns_(retry_ns), active_(std::make_unique<EvdevJoystick>(cfg, clock)) {
  worker_ = std::thread([this] { work(); });
}

ReopeningJoystick::~ReopeningJoystick() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  worker_.join();
}

hal::JoystickState ReopeningJoystick::read() {
  hal::JoystickState s = active_->read();
  if (s.connected || !hard_loss(active_->disconnect_reason())) return s;
  // The worker polls the handshake; the loop never signals it (no system call on this side).
  int h = handoff_.load(std::memory_order_acquire);
  if (h == kIdle) {
    handoff_.store(kWanted, std::memory_order_release);
  } else if (h == kReady) {
    std::swap(active_, spare_);  // two pointers: no allocation, nothing closed here
    handoff_.store(kRetired, std::memory_order_release);
    reopens_.fetch_add(1, std::memory_order_relaxed);
    s = active_->read();
  }
  return s;
}

void ReopeningJoystick::work() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    const int h = handoff_.load(std::memory_order_acquire);
    if (h == kWanted) {
      lock.unlock();
      try {
        spare_ = std::make_unique<EvdevJoystick>(cfg_, clock_);
        handoff_.store(kReady, std::memory_order_release);
      } catch (const std::exception&) {
        failed_.fetch_add(1, std::memory_order_relaxed);  // not there yet: try again after retry_ns
      }
      lock.lock();
    } else if (h == kRetired) {
      lock.unlock();
      spare_.reset();  // closes the lost device's descriptor, off the loop thread
      handoff_.store(kIdle, std::memory_order_release);
      lock.lock();
      continue;
    }
    wake_.wait_for(lock, std::chrono::nanoseconds(retry_ns_), [this] { return stop_; });
  }
}

}  // namespace ema::drivers::input
