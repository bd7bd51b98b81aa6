#include "firmware/rt/rt_setup.hpp"

#include <alloca.h>
#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstring>

namespace ema::firmware::rt {
namespace {

// AddressSanitizer's runtime replaces mlockall() with a no-op that reports success.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kMlockIgnored = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kMlockIgnored = true;
#else
constexpr bool kMlockIgnored = false;
#endif
#else
constexpr bool kMlockIgnored = false;
#endif

constexpr std::size_t kMaxPrefaultBytes = 64u * 1024 * 1024;
// Kept free below the pre-faulted region so that the set-up's own frames and the loop's fit.
constexpr std::size_t kStackMarginBytes = 64u * 1024;

__attribute__((format(printf, 4, 5))) void warn(const RtSetupConfig& cfg, RtSetupReport& report, int err,
                                                const char* fmt, ...) {
  char line[320];
  char what[256];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(what, sizeof what, fmt, ap);
  va_end(ap);
  if (err != 0) {
    std::snprintf(line, sizeof line, "%s (%s%s)", what, err == EPERM ? "EPERM: " : "", std::strerror(err));
  } else {
    std::snprintf(line, sizeof line, "%s", what);
  }
  ++report.warnings;
  if (cfg.warn) cfg.warn(cfg.warn_context, line);
}

// Touches n bytes of stack below this frame, so that later growth into them never page-faults (with
// mlockall(MCL_FUTURE) they also stay resident). noinline so the region is really below the caller.
__attribute__((noinline)) void touch_stack(std::size_t n) {
  auto* p = static_cast<volatile unsigned char*>(alloca(n));
  const auto page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  for (std::size_t i = 0; i < n; i += page) p[i] = 0;
  p[n - 1] = 0;
}

// Bytes of stack still available below the current frame, or 0 when unknown.
std::size_t stack_available() {
  pthread_attr_t attr;
  if (pthread_getattr_np(pthread_self(), &attr) != 0) return 0;
  void* base = nullptr;
  std::size_t size = 0;
  const int rc = pthread_attr_getstack(&attr, &base, &size);
  pthread_attr_destroy(&attr);
  if (rc != 0) return 0;
  const auto here = reinterpret_cast<std::uintptr_t>(&attr);
  const auto low = reinterpret_cast<std::uintptr_t>(base);
  return here > low ? here - low : 0;
}

void lock_memory(const RtSetupConfig& cfg, RtSetupReport& report) {
  if (kMlockIgnored) {
    warn(cfg, report, 0,
         "mlockall(MCL_CURRENT|MCL_FUTURE) refused: AddressSanitizer builds ignore it; memory is not locked");
  } else if (::mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    report.memory_locked = true;
  } else {
    warn(cfg, report, errno,
         "mlockall(MCL_CURRENT|MCL_FUTURE) refused; memory is not locked, the loop may page-fault");
  }
}

// One frame below apply(): stack_available() and the touched region sit that much lower, well inside
// kStackMarginBytes, and the frame in between is touched by the call itself.
void prefault_stack(const RtSetupConfig& cfg, RtSetupReport& report) {
  const std::size_t avail = stack_available();
  if (avail != 0 && cfg.prefault_stack_bytes + kStackMarginBytes > avail) {
    warn(cfg, report, 0, "stack pre-fault of %zu bytes does not fit the thread's stack (%zu bytes left); not done",
         cfg.prefault_stack_bytes, avail);
  } else {
    touch_stack(cfg.prefault_stack_bytes);
    report.stack_prefaulted = true;
  }
}

void pin_to_cpu(const RtSetupConfig& cfg, RtSetupReport& report) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(static_cast<std::size_t>(cfg.cpu), &set);
  const int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  if (rc == 0) {
    report.affinity = true;
  } else {
    warn(cfg, report, rc, "CPU affinity to CPU %d refused; the thread may migrate", cfg.cpu);
  }
}

void run_fifo(const RtSetupConfig& cfg, RtSetupReport& report) {
  sched_param sp{};
  sp.sched_priority = cfg.priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  if (rc == 0) {
    report.fifo = true;
  } else {
    warn(cfg, report, rc,
         "SCHED_FIFO priority %d refused (needs CAP_SYS_NICE or RLIMIT_RTPRIO >= priority); running at the "
         "default policy, wake-up latency is not bounded",
         cfg.priority);
  }
}

// The open /dev/cpu_dma_latency holding 0 us, or -1 (with a warning) when it cannot be held.
int hold_cpu_dma_latency(const RtSetupConfig& cfg, RtSetupReport& report) {
  // The PM QoS request (as cyclictest makes) keeps CPUs out of deep idle states while the fd is open.
  const int fd = ::open("/dev/cpu_dma_latency", O_WRONLY | O_CLOEXEC);
  const std::int32_t zero = 0;
  if (fd >= 0 && ::write(fd, &zero, sizeof zero) == static_cast<ssize_t>(sizeof zero)) {
    report.cpu_dma_latency = true;
    return fd;
  }
  const int err = errno;
  if (fd >= 0) ::close(fd);
  warn(cfg, report, err, "/dev/cpu_dma_latency not held at 0 us; CPUs may enter deep idle states");
  return -1;
}

}  // namespace

void warn_to_stderr(void*, const char* line) { std::fprintf(stderr, "ema-rt: warning: %s\n", line); }

std::optional<std::string> RtSetupConfig::validate() const {
  if (priority < 0 || priority > 99)
    return "rt.priority = " + std::to_string(priority) + ": allowed 0 (default policy) or 1..99 (SCHED_FIFO)";
  if (prefault_stack_bytes > kMaxPrefaultBytes)
    return "rt.prefault_stack_bytes = " + std::to_string(prefault_stack_bytes) + ": allowed 0.." +
           std::to_string(kMaxPrefaultBytes);
  if (cpu < -1 || cpu >= CPU_SETSIZE)
    return "rt.cpu = " + std::to_string(cpu) + ": allowed -1 (no affinity) or 0.." + std::to_string(CPU_SETSIZE - 1);
  return std::nullopt;
}

RtSetup::~RtSetup() { release(); }

void RtSetup::release() {
  if (dma_latency_fd_ >= 0) ::close(dma_latency_fd_);
  dma_latency_fd_ = -1;
}

RtSetupReport RtSetup::apply(const RtSetupConfig& cfg) {
  RtSetupReport report;
  if (cfg.lock_memory) lock_memory(cfg, report);
  if (cfg.prefault_stack_bytes > 0) prefault_stack(cfg, report);
  if (cfg.cpu >= 0) pin_to_cpu(cfg, report);
  if (cfg.priority > 0) run_fifo(cfg, report);
  if (cfg.hold_cpu_dma_latency && dma_latency_fd_ < 0) dma_latency_fd_ = hold_cpu_dma_latency(cfg, report);
  return report;
}

}  // namespace ema::firmware::rt
