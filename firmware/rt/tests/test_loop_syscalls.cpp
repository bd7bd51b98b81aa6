// The running loop makes no blocking system call: in a child process, a seccomp-bpf filter installed on
// the loop thread after the real-time set-up allows only clock_nanosleep, clock_gettime (normally served
// by the vDSO without entering the kernel), rt_sigreturn (the stop signal's handler returns through it)
// and exit; any other system call traps (SIGSYS), the handler records its number and the child exits.
//
// Why seccomp and not strace: the kernel itself checks every system call of that one thread, including
// any made inside libc, and names the offending one; it needs no extra package, no ptrace (which changes
// the timing it observes) and no parsing of trace output to find which thread is the loop.
#include "firmware/rt/fixed_rate_runner.hpp"
#include "firmware/rt/ring_event_sink.hpp"
#include "firmware/rt/ring_telemetry_sink.hpp"
#include "firmware/rt/stop_signal.hpp"
#include "firmware/rt/telemetry_logger.hpp"

#include <gtest/gtest.h>

#include <linux/audit.h>
#include <linux/filter.h>
#include <linux/seccomp.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <memory>
#include <thread>
#include <vector>

namespace ema::firmware::rt {
namespace {

#if defined(__x86_64__)
constexpr std::uint32_t kAuditArch = AUDIT_ARCH_X86_64;
#elif defined(__aarch64__)
constexpr std::uint32_t kAuditArch = AUDIT_ARCH_AARCH64;
#elif defined(__arm__)
constexpr std::uint32_t kAuditArch = AUDIT_ARCH_ARM;
#else
#error "add the AUDIT_ARCH_ value of this architecture"
#endif

// Sanitizer runtimes wrap signal handlers and call sigaltstack() around them; that is theirs, not the
// loop's, and happens only while a signal is delivered.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_UNDEFINED__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(undefined_behavior_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

constexpr int kExitOk = 0;
constexpr int kExitTrapped = 10;
constexpr int kExitNoSeccomp = 20;

struct Shared {
  std::atomic<int> syscall_nr{-1};
  std::atomic<std::uint64_t> cycles{0};
  std::atomic<std::uint64_t> events{0};  ///< events the loop pushed into the event ring
};
Shared* g_shared = nullptr;

// exit_group itself, not _exit(): sanitizer runtimes intercept _exit() to run their own checks, which
// make system calls the filter would trap.
[[noreturn]] void exit_now(int code) {
  ::syscall(SYS_exit_group, code);
  __builtin_unreachable();
}

extern "C" void on_sigsys(int, siginfo_t* si, void*) {
  g_shared->syscall_nr.store(si->si_syscall);
  exit_now(kExitTrapped);
}

// Installs the filter on the calling thread only (no SECCOMP_FILTER_FLAG_TSYNC). False if unsupported.
bool restrict_this_thread_to_the_loops_syscalls() {
  std::vector<sock_filter> f;
  f.push_back(BPF_STMT(BPF_LD | BPF_W | BPF_ABS, offsetof(seccomp_data, arch)));
  f.push_back(BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, kAuditArch, 1, 0));
  f.push_back(BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_KILL_PROCESS));
  f.push_back(BPF_STMT(BPF_LD | BPF_W | BPF_ABS, offsetof(seccomp_data, nr)));
  const auto allow = [&f](long nr) {
    f.push_back(BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, static_cast<std::uint32_t>(nr), 0, 1));
    f.push_back(BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_ALLOW));
  };
  allow(__NR_clock_nanosleep);
  allow(__NR_clock_gettime);
#ifdef __NR_clock_nanosleep_time64
  allow(__NR_clock_nanosleep_time64);  // 32-bit ABIs with 64-bit time_t
#endif
#ifdef __NR_clock_gettime64
  allow(__NR_clock_gettime64);
#endif
  allow(__NR_rt_sigreturn);
  allow(__NR_exit);
  allow(__NR_exit_group);
  if (kSanitized) allow(__NR_sigaltstack);
  f.push_back(BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_TRAP));
  sock_fprog prog{static_cast<unsigned short>(f.size()), f.data()};
  if (::prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0) != 0) return false;
  return ::prctl(PR_SET_SECCOMP, SECCOMP_MODE_FILTER, &prog, 0, 0) == 0;
}

/// A loop body shaped like the controller's: fill a record, hand it to the telemetry ring, and an event to
/// the event log's ring (stamped with CLOCK_REALTIME there), every cycle.
class TelemetryTask final : public CycleTask {
 public:
  TelemetryTask(hal::TelemetrySink& sink, hal::EventSink& events) : sink_(sink), events_(events) {}
  void cycle(const CycleInfo& info) override {
    record_.t_ns = info.now_ns;
    record_.u_tpm[0] = 1e-9 * static_cast<double>(info.wake_latency_ns);
    sink_.record(record_);
    event_.t_ns = info.now_ns;
    events_.record(event_);
  }

 private:
  hal::TelemetrySink& sink_;
  hal::EventSink& events_;
  hal::TelemetryRecord record_;
  hal::EventRecord event_;
};

class CountingEventWriter final : public RecordWriter<hal::EventRecord> {
 public:
  void write(const hal::EventRecord&) override { ++n; }
  std::uint64_t n = 0;
};

class CountingWriter final : public RecordWriter<hal::TelemetryRecord> {
 public:
  void write(const hal::TelemetryRecord&) override { ++n; }
  std::uint64_t n = 0;
};

/// Runs child() in a forked process with g_shared mapped in both; returns the wait status.
template <typename F>
int in_child(F child) {
  void* mem = ::mmap(nullptr, sizeof(Shared), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (mem == MAP_FAILED) return -1;
  g_shared = new (mem) Shared;
  const pid_t pid = ::fork();
  if (pid == 0) {
    struct sigaction sa {};
    sa.sa_sigaction = &on_sigsys;
    sa.sa_flags = SA_SIGINFO;
    sigemptyset(&sa.sa_mask);
    ::sigaction(SIGSYS, &sa, nullptr);
    ::_exit(child());
  }
  int status = -1;
  ::waitpid(pid, &status, 0);
  return status;
}

TEST(rt_LoopSyscalls, TheFilterCatchesASystemCallOutsideTheAllowedSet) {
  // The harness is not vacuous: a getppid() on the filtered thread traps and is named.
  if (kSanitized)
    GTEST_SKIP() << "sanitizer runtimes make system calls of their own on the filtered thread before the "
                    "probe; the plain build (the dev preset CI runs) checks this";
  const int status = in_child([] {
    if (!restrict_this_thread_to_the_loops_syscalls()) return kExitNoSeccomp;
    (void)::syscall(SYS_getppid);
    return kExitOk;
  });
  if (WIFEXITED(status) && WEXITSTATUS(status) == kExitNoSeccomp) GTEST_SKIP() << "no seccomp filters here";
  ASSERT_TRUE(WIFEXITED(status)) << "status " << status;
  EXPECT_EQ(WEXITSTATUS(status), kExitTrapped);
  EXPECT_EQ(g_shared->syscall_nr.load(), SYS_getppid);
}

TEST(rt_LoopSyscalls, TheRunningLoopOnlySleepsAndReadsTheClock) {
  // Full real-time set-up (as root here: SCHED_FIFO 50, mlockall, pre-faulted stack; without privilege it
  // warns and goes on), a logger thread draining the telemetry ring, then the filter on the loop thread
  // and a loop that SIGTERM stops after about 200 cycles of 1 ms. Exit 0 means no other system call.
  if (kSanitized)
    GTEST_SKIP() << "sanitizer runtimes make system calls of their own inside the loop (UBSan's vptr check "
                    "probes memory through a pipe on the first virtual call); run this in a plain build";
  const int status = in_child([] {
    static TelemetryRing ring;
    RingTelemetrySink<kTelemetryRingCapacity> sink(ring);
    CountingWriter writer;
    TelemetryLogger<hal::TelemetryRecord, kTelemetryRingCapacity> logger(ring, writer);
    logger.start();
    static EventRing event_ring;
    RingEventSink event_sink(event_ring);
    CountingEventWriter event_writer;
    TelemetryLogger<hal::EventRecord, kEventRingCapacity> event_logger(event_ring, event_writer);
    event_logger.start();
    static std::atomic<bool> stop{false};
    StopSignals signals(stop);
    TelemetryTask task(sink, event_sink);
    RunnerConfig c;
    c.rt.priority = 50;
    c.rt.hold_cpu_dma_latency = false;
    c.rt.warn = nullptr;
    auto runner = std::make_unique<FixedRateRunner>(c, task);
    runner->prepare();
    // Another thread asks the loop to stop, as a SIGTERM from systemd would (process-directed: any thread
    // may run the handler, including the filtered loop thread, whose return needs rt_sigreturn).
    std::thread([] {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      ::kill(::getpid(), SIGTERM);
    }).detach();
    if (!restrict_this_thread_to_the_loops_syscalls()) return kExitNoSeccomp;
    runner->loop(stop);
    g_shared->cycles.store(runner->stats().cycles.load());
    g_shared->events.store(event_ring.pushed());
    // Straight to exit_group: destructors (join, sigaction, free) would make system calls of their own.
    exit_now(kExitOk);
  });
  if (WIFEXITED(status) && WEXITSTATUS(status) == kExitNoSeccomp) GTEST_SKIP() << "no seccomp filters here";
  ASSERT_TRUE(WIFEXITED(status)) << "child killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  EXPECT_EQ(WEXITSTATUS(status), kExitOk) << "the loop thread made system call " << g_shared->syscall_nr.load()
                                          << " (see /usr/include/asm/unistd_64.h)";
  EXPECT_GT(g_shared->cycles.load(), 10u);
  EXPECT_GT(g_shared->events.load(), 10u);
}

}  // namespace
}  // namespace ema::firmware::rt
