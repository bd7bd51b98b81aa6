#include "firmware/rt/stop_signal.hpp"

#include <signal.h>

#include <stdexcept>

namespace ema::firmware::rt {
namespace {

static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<std::atomic<bool>*>::is_always_lock_free &&
                  std::atomic<int>::is_always_lock_free,
              "signal handlers may only touch lock-free atomics");

std::atomic<std::atomic<bool>*> g_flag{nullptr};
std::atomic<int> g_received{0};
struct sigaction g_old_int {};
struct sigaction g_old_term {};

extern "C" void on_stop_signal(int) {
  g_received.fetch_add(1, std::memory_order_relaxed);
  if (std::atomic<bool>* f = g_flag.load(std::memory_order_acquire)) f->store(true, std::memory_order_release);
}

}  // namespace

StopSignals::StopSignals(std::atomic<bool>& flag) {
  std::atomic<bool>* expected = nullptr;
  if (!g_flag.compare_exchange_strong(expected, &flag)) throw std::logic_error("StopSignals installed twice");
  g_received.store(0, std::memory_order_relaxed);
  struct sigaction sa {};
  sa.sa_handler = &on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: clock_nanosleep returns EINTR and the loop looks at the flag at once
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
  g_flag.store(nullptr, std::memory_order_release);
}

int StopSignals::received() { return g_received.load(std::memory_order_relaxed); }

}  // namespace ema::firmware::rt
