#include "firmware/system_check/limits_check.hpp"

#include "firmware/system_check/sysfs.hpp"

#include <fcntl.h>
#include <linux/capability.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace ema::firmware::system_check {
namespace {

std::uint64_t soft_limit(int resource) {
  rlimit rl{};
  if (::getrlimit(resource, &rl) != 0) return 0;
  return rl.rlim_cur == RLIM_INFINITY ? kUnlimited : static_cast<std::uint64_t>(rl.rlim_cur);
}

bool has_capability(const ProcessFacts& p, int cap) { return (p.capabilities >> cap) & 1U; }

std::string limit_text(std::uint64_t v) { return v == kUnlimited ? "unlimited" : std::to_string(v); }

std::string bytes_text(std::uint64_t b) {
  if (b == kUnlimited) return "unlimited";
  return std::to_string(b) + " B (" + std::to_string(b / (1024 * 1024)) + " MiB)";
}

}  // namespace

ProcessFacts read_process_facts(const std::string& root) {
  ProcessFacts p;
  p.rtprio_limit = soft_limit(RLIMIT_RTPRIO);
  p.memlock_limit_bytes = soft_limit(RLIMIT_MEMLOCK);
  const std::string status = "/proc/self/status";
  if (const auto cap = status_field(root, status, "CapEff")) {
    p.capabilities = std::strtoull(cap->c_str(), nullptr, 16);
  }
  if (const auto vm = status_field(root, status, "VmSize")) {  // "123456 kB"
    p.mapped_bytes = std::strtoull(vm->c_str(), nullptr, 10) * 1024;
  }
  if (const auto cpus = status_field(root, status, "Cpus_allowed_list")) {
    if (const auto list = parse_cpu_list(*cpus)) p.cpus_allowed = *list;
  }
  return p;
}

CheckLine check_rt_priority(const ProcessFacts& p, const RuntimeConfig& r) {
  CheckLine l;
  l.name = "rt priority";
  const std::string limits = "RLIMIT_RTPRIO " + limit_text(p.rtprio_limit) + ", CAP_SYS_NICE " +
                             (has_capability(p, CAP_SYS_NICE) ? "held" : "not held");
  l.found = limits;
  if (r.priority == 0) {
    l.expected = "nothing (runtime.priority = 0: the default policy)";
    return l;
  }
  const std::string prio = std::to_string(r.priority);
  l.expected = "SCHED_FIFO " + prio + " allowed (runtime.priority = " + prio + "): CAP_SYS_NICE or RLIMIT_RTPRIO >= " +
               prio;
  // kUnlimited is the largest value, so it passes the comparison too.
  if (has_capability(p, CAP_SYS_NICE) || p.rtprio_limit >= static_cast<std::uint64_t>(r.priority)) return l;
  l.outcome = Outcome::kFail;
  l.found += ": SCHED_FIFO " + prio + " would be refused, the loop would run at the default policy";
  l.fix = "LimitRTPRIO=" + prio + " in the service's unit (ulimit -r " + prio +
          " in this shell, or an rtprio line in /etc/security/limits.d/), or AmbientCapabilities=CAP_SYS_NICE";
  return l;
}

CheckLine check_memlock(const ProcessFacts& p, const RuntimeConfig& r) {
  CheckLine l;
  l.name = "memory lock";
  l.found = "RLIMIT_MEMLOCK " + bytes_text(p.memlock_limit_bytes) + ", CAP_IPC_LOCK " +
            (has_capability(p, CAP_IPC_LOCK) ? "held" : "not held") + ", this process maps " +
            bytes_text(p.mapped_bytes);
  if (!r.lock_memory) {
    l.expected = "nothing (runtime.lock_memory = false)";
    return l;
  }
  l.expected = "mlockall(MCL_CURRENT | MCL_FUTURE) allowed (runtime.lock_memory = true): CAP_IPC_LOCK or "
               "RLIMIT_MEMLOCK unlimited";
  if (has_capability(p, CAP_IPC_LOCK) || p.memlock_limit_bytes == kUnlimited) return l;
  l.fix = "LimitMEMLOCK=infinity in the service's unit (ulimit -l unlimited in this shell), or "
          "AmbientCapabilities=CAP_IPC_LOCK";
  if (p.memlock_limit_bytes < p.mapped_bytes) {
    l.outcome = Outcome::kFail;
    l.found += ": mlockall would be refused, memory would not be locked";
  } else {
    l.outcome = Outcome::kWarn;
    l.found += ": mlockall succeeds, but every mapping beyond the limit after it (a thread's stack, a buffer) fails";
  }
  return l;
}

CheckLine check_dma_latency(const std::string& root, const RuntimeConfig& r) {
  CheckLine l;
  l.name = "cpu dma latency";
  const std::string path = root + "/dev/cpu_dma_latency";
  // Opening it registers a PM QoS request that only a write makes binding; it ends at close.
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  const int err = errno;
  if (fd >= 0) ::close(fd);
  l.found = fd >= 0 ? "/dev/cpu_dma_latency writable" : "/dev/cpu_dma_latency: " + std::string(std::strerror(err));
  if (!r.hold_cpu_dma_latency) {
    l.expected = "nothing (runtime.hold_cpu_dma_latency = false)";
    return l;
  }
  l.expected = "writable (runtime.hold_cpu_dma_latency = true: held at 0 us while running)";
  if (fd < 0) {
    l.outcome = Outcome::kWarn;
    l.found += ": CPUs may enter deep idle states, adding wake-up latency";
    l.fix = "run as root, or grant write access to /dev/cpu_dma_latency with a udev rule "
            "(KERNEL==\"cpu_dma_latency\", GROUP=\"<the service's group>\", MODE=\"0660\")";
  }
  return l;
}

}  // namespace ema::firmware::system_check
