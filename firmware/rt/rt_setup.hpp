// Real-time set-up of the calling thread: SCHED_FIFO, mlockall, a pre-faulted stack, CPU affinity.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

namespace ema::firmware::rt {

/// Receives one human-readable line per problem. Called at set-up only (may allocate, may block).
using WarningFn = void (*)(void* context, const char* line);

/// Prints the line to stderr, prefixed "ema-rt: warning: ".
void warn_to_stderr(void* context, const char* line);

struct RtSetupConfig {
  int priority = 80;                          ///< SCHED_FIFO priority 1..99; 0 keeps the default policy
  bool lock_memory = true;                    ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  std::size_t prefault_stack_bytes = 256 * 1024;  ///< [bytes] stack touched once so the loop never faults it in
  int cpu = -1;                               ///< CPU to pin the thread to; -1 leaves the affinity alone
  bool hold_cpu_dma_latency = true;           ///< keep /dev/cpu_dma_latency at 0 us while the set-up lives
  WarningFn warn = &warn_to_stderr;           ///< where warnings go
  void* warn_context = nullptr;

  /// Empty when valid; otherwise "rt.<field> = <value>: allowed <range>".
  std::optional<std::string> validate() const;
};

/// What set-up obtained. A feature that was asked for and refused produced exactly one warning line.
struct RtSetupReport {
  bool fifo = false;             ///< the thread runs SCHED_FIFO at the configured priority
  bool memory_locked = false;    ///< mlockall succeeded
  bool stack_prefaulted = false; ///< the requested stack bytes were touched (and locked, if memory is)
  bool affinity = false;         ///< the thread is pinned to the configured CPU
  bool cpu_dma_latency = false;  ///< /dev/cpu_dma_latency is held at 0
  int warnings = 0;              ///< lines sent to the warning function
  /// True when everything that was asked for was obtained.
  bool complete() const { return warnings == 0; }
};

/// Applies the configuration to the calling thread (mlockall to the whole process). Without the privilege
/// (EPERM: no CAP_SYS_NICE / CAP_IPC_LOCK and too low RLIMIT_RTPRIO / RLIMIT_MEMLOCK) or on any other
/// refusal, it carries on and reports one warning line per feature that is missing. Call it on the thread
/// that will run the loop, before the loop. The cpu_dma_latency request is held open until release() or the
/// destructor of RtSetup.
class RtSetup {
 public:
  RtSetup() = default;
  ~RtSetup();
  RtSetup(const RtSetup&) = delete;
  RtSetup& operator=(const RtSetup&) = delete;

  RtSetupReport apply(const RtSetupConfig& cfg);
  /// Closes the cpu_dma_latency request. Idempotent.
  void release();

 private:
  int dma_latency_fd_ = -1;
};

}  // namespace ema::firmware::rt
