// Pre-flight: may this process get what [runtime] asks for (SCHED_FIFO at runtime.priority, mlockall,
// /dev/cpu_dma_latency)? The limits and capabilities checked are the ones of the process that runs the
// check: run it the way the service runs (same user, same limits).
#pragma once

#include "firmware/config/runtime_config.hpp"
#include "firmware/system_check/check_line.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace ema::firmware::system_check {

inline constexpr std::uint64_t kUnlimited = ~std::uint64_t{0};

/// What the kernel grants the calling process.
struct ProcessFacts {
  std::uint64_t rtprio_limit = 0;         ///< RLIMIT_RTPRIO soft limit; kUnlimited for RLIM_INFINITY
  std::uint64_t memlock_limit_bytes = 0;  ///< [B] RLIMIT_MEMLOCK soft limit; kUnlimited for RLIM_INFINITY
  std::uint64_t capabilities = 0;         ///< effective capability mask (CapEff)
  std::uint64_t mapped_bytes = 0;         ///< [B] the process's mapped memory now (VmSize)
  std::vector<int> cpus_allowed;          ///< CPUs the process may run on (Cpus_allowed_list)
};

/// The soft limits from getrlimit, the rest from root + /proc/self/status (CapEff, VmSize,
/// Cpus_allowed_list; fields it cannot read stay 0 or empty).
ProcessFacts read_process_facts(const std::string& root);

/// runtime.priority > 0 needs CAP_SYS_NICE or RLIMIT_RTPRIO >= priority; without them SCHED_FIFO is
/// refused and the loop runs at the default policy: fail.
CheckLine check_rt_priority(const ProcessFacts& p, const RuntimeConfig& r);

/// runtime.lock_memory needs CAP_IPC_LOCK or RLIMIT_MEMLOCK unlimited. A finite limit below what the
/// process maps now refuses mlockall(MCL_CURRENT) at once: fail. A finite limit above it: warn, since
/// with MCL_FUTURE every later mapping beyond the limit (a thread's stack, a buffer) fails.
CheckLine check_memlock(const ProcessFacts& p, const RuntimeConfig& r);

/// runtime.hold_cpu_dma_latency needs root + /dev/cpu_dma_latency open for writing; without it the
/// controller carries on with deeper idle states: warn.
CheckLine check_dma_latency(const std::string& root, const RuntimeConfig& r);

}  // namespace ema::firmware::system_check
