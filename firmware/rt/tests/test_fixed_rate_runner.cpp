// Behaviour of the runner: counts, flags and call sequences, never precise durations (shared machines).
#include "firmware/rt/fixed_rate_runner.hpp"
#include "firmware/rt/loop_summary.hpp"
#include "firmware/rt/stop_signal.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace ema::firmware::rt {
namespace {

using namespace std::chrono_literals;

// Unprivileged, light settings for tests on a shared machine: default policy, no mlockall.
RunnerConfig quiet_config(std::int64_t period_ns, std::uint64_t max_cycles) {
  RunnerConfig c;
  c.period_ns = period_ns;
  c.max_cycles = max_cycles;
  c.rt.priority = 0;
  c.rt.lock_memory = false;
  c.rt.prefault_stack_bytes = 64 * 1024;
  c.rt.hold_cpu_dma_latency = false;
  return c;
}

void collect(void* ctx, const char* line) { static_cast<std::vector<std::string>*>(ctx)->emplace_back(line); }

/// Sleeps on the cycles whose index is listed; records what the runner told it.
class ScriptedTask final : public CycleTask {
 public:
  ScriptedTask(std::vector<std::uint64_t> slow, std::chrono::milliseconds sleep)
      : slow_(std::move(slow)), sleep_(sleep) {
    infos.reserve(1000);
  }
  void cycle(const CycleInfo& info) override {
    infos.push_back(info);
    for (std::uint64_t s : slow_)
      if (s == info.index) std::this_thread::sleep_for(sleep_);
  }
  void on_overrun_fault(const CycleInfo& info) override { faults.push_back(info); }

  std::vector<CycleInfo> infos;
  std::vector<CycleInfo> faults;

 private:
  std::vector<std::uint64_t> slow_;
  std::chrono::milliseconds sleep_;
};

TEST(rt_FixedRateRunner, ACallbackThatSleepsPastThePeriodCountsOverrunsSlipsAndSkips) {
  // 1 ms period, every one of 5 cycles sleeps 3 ms: each compute time >= 3 ms > 1 ms is an overrun (5);
  // consecutive wake-ups are >= 3 ms > 1.2 ms apart, so every wake-up after the first is a slip (4); each
  // cycle ends >= 3 ms after its due instant, so at least the next 2 instants of the grid passed (>= 10).
  ScriptedTask task({0, 1, 2, 3, 4}, 3ms);
  auto runner = std::make_unique<FixedRateRunner>(quiet_config(1'000'000, 5), task);
  std::atomic<bool> stop{false};
  runner->run(stop);
  const LoopStats& s = runner->stats();
  EXPECT_EQ(s.cycles.load(), 5u);
  EXPECT_EQ(s.overruns.load(), 5u);
  EXPECT_EQ(s.slips.load(), 4u);
  EXPECT_GE(s.skipped.load(), 10u);
  EXPECT_GE(s.compute.percentile_ns(0.5), 3'000'000);
  EXPECT_TRUE(runner->overrun_fault());
}

TEST(rt_FixedRateRunner, OverrunsThatAreNotConsecutiveAreNoFault) {
  // Limit 3; cycles 1,2 and 4,5 overrun (bursts of 2) with quick cycles between: no fault. A 50 ms period
  // against a 60 ms sleep keeps the quick cycles (microseconds of work) far from overrunning even on a
  // loaded machine.
  ScriptedTask task({1, 2, 4, 5}, 60ms);
  auto runner = std::make_unique<FixedRateRunner>(quiet_config(50'000'000, 8), task);
  std::atomic<bool> stop{false};
  runner->run(stop);
  EXPECT_EQ(runner->stats().overruns.load(), 4u);
  EXPECT_FALSE(runner->overrun_fault());
  EXPECT_TRUE(task.faults.empty());
  // The runner told the task about the current burst: 2 after cycles 1-2, reset by the quick cycle 3.
  ASSERT_EQ(task.infos.size(), 8u);
  EXPECT_EQ(task.infos[3].consecutive_overruns, 2);
  EXPECT_EQ(task.infos[4].consecutive_overruns, 0);
}

TEST(rt_FixedRateRunner, ThreeConsecutiveOverrunsRaiseTheFaultOnce) {
  // Cycles 2, 3, 4, 5 overrun: the fault fires when the third of them (cycle 4) ends, once, and stays
  // latched; the next cycle sees it in CycleInfo.
  ScriptedTask task({2, 3, 4, 5}, 60ms);
  auto runner = std::make_unique<FixedRateRunner>(quiet_config(50'000'000, 8), task);
  std::atomic<bool> stop{false};
  runner->run(stop);
  ASSERT_EQ(task.faults.size(), 1u);
  EXPECT_EQ(task.faults[0].index, 4u);
  EXPECT_EQ(task.faults[0].consecutive_overruns, 3);
  EXPECT_TRUE(task.faults[0].overrun_fault);
  EXPECT_TRUE(runner->overrun_fault());
  EXPECT_EQ(runner->stats().overrun_faults.load(), 1u);
  ASSERT_EQ(task.infos.size(), 8u);
  EXPECT_FALSE(task.infos[4].overrun_fault);
  EXPECT_TRUE(task.infos[5].overrun_fault);
  EXPECT_TRUE(task.infos[7].overrun_fault);
}

TEST(rt_FixedRateRunner, DueInstantsLieOnTheGridOfThePeriod) {
  // Absolute-time scheduling: every due instant is the first one plus a whole number of periods, so
  // errors never accumulate, and each cycle is due after the previous one.
  ScriptedTask task({}, 0ms);
  constexpr std::int64_t kPeriod = 2'000'000;
  auto runner = std::make_unique<FixedRateRunner>(quiet_config(kPeriod, 20), task);
  std::atomic<bool> stop{false};
  runner->run(stop);
  ASSERT_EQ(task.infos.size(), 20u);
  for (std::size_t k = 1; k < task.infos.size(); ++k) {
    const std::int64_t d = task.infos[k].scheduled_ns - task.infos[0].scheduled_ns;
    EXPECT_EQ(d % kPeriod, 0) << "cycle " << k;
    EXPECT_GT(task.infos[k].scheduled_ns, task.infos[k - 1].scheduled_ns);
    EXPECT_EQ(task.infos[k].index, k);
    // clock_nanosleep with TIMER_ABSTIME never returns before the instant.
    EXPECT_GE(task.infos[k].wake_latency_ns, 0);
  }
}

TEST(rt_FixedRateRunner, TheStopFlagEndsTheLoop) {
  ScriptedTask task({}, 0ms);
  auto runner = std::make_unique<FixedRateRunner>(quiet_config(1'000'000, 0), task);
  std::atomic<bool> stop{false};
  std::thread loop([&] { runner->run(stop); });
  std::this_thread::sleep_for(30ms);
  stop.store(true);
  loop.join();  // returns: the test would hang otherwise (ctest's timeout)
  EXPECT_GT(runner->stats().cycles.load(), 0u);
}

TEST(rt_FixedRateRunner, AStopFlagSetBeforeTheStartRunsNoCycle) {
  ScriptedTask task({}, 0ms);
  auto runner = std::make_unique<FixedRateRunner>(quiet_config(1'000'000, 0), task);
  std::atomic<bool> stop{true};
  runner->run(stop);
  EXPECT_EQ(runner->stats().cycles.load(), 0u);
}

TEST(rt_FixedRateRunner, SigtermSetsTheStopFlagAndEndsTheLoop) {
  ScriptedTask task({}, 0ms);
  auto runner = std::make_unique<FixedRateRunner>(quiet_config(1'000'000, 0), task);
  std::atomic<bool> stop{false};
  {
    StopSignals signals(stop);
    std::thread loop([&] { runner->run(stop); });
    std::this_thread::sleep_for(20ms);
    ASSERT_EQ(::kill(::getpid(), SIGTERM), 0);
    loop.join();
    EXPECT_EQ(StopSignals::received(), 1);
  }
  EXPECT_TRUE(stop.load());
  EXPECT_THROW(
      {
        StopSignals a(stop);
        StopSignals b(stop);
      },
      std::logic_error);
}

TEST(rt_FixedRateRunner, RunsAPlainCallableThroughCallableTask) {
  // A lambda held by reference: no std::function, nothing allocated to adapt it.
  std::uint64_t seen = 0;
  auto body = [&seen](const CycleInfo& info) { seen = info.index + 1; };
  CallableTask<decltype(body)> task(body);
  auto runner = std::make_unique<FixedRateRunner>(quiet_config(1'000'000, 7), task);
  std::atomic<bool> stop{false};
  runner->run(stop);
  EXPECT_EQ(seen, 7u);
}

TEST(rt_RunnerConfig, AnInvalidPeriodIsRefusedNamingFieldValueAndRange) {
  RunnerConfig c;
  c.period_ns = 0;
  const auto err = c.validate();
  ASSERT_TRUE(err.has_value());
  EXPECT_NE(err->find("rt.period_ns = 0"), std::string::npos) << *err;
  EXPECT_NE(err->find("allowed 10000..1000000000"), std::string::npos) << *err;
  ScriptedTask task({}, 0ms);
  EXPECT_THROW(FixedRateRunner(c, task), std::invalid_argument);

  RunnerConfig p;
  p.rt.priority = 120;
  ASSERT_TRUE(p.validate().has_value());
  EXPECT_NE(p.validate()->find("rt.priority = 120"), std::string::npos);
  RunnerConfig f;
  f.overrun_fault_count = 0;
  EXPECT_NE(f.validate().value_or("").find("rt.overrun_fault_count = 0"), std::string::npos);
}

TEST(rt_RtSetup, ARefusedAffinityGivesOneWarningAndSetUpGoesOn) {
  // CPU 1023 exists on no machine here: the kernel refuses it (EINVAL). One line, naming the CPU.
  std::vector<std::string> lines;
  RtSetupConfig c;
  c.priority = 0;
  c.lock_memory = false;
  c.prefault_stack_bytes = 16 * 1024;
  c.hold_cpu_dma_latency = false;
  c.cpu = CPU_SETSIZE - 1;
  c.warn = &collect;
  c.warn_context = &lines;
  RtSetup setup;
  const RtSetupReport r = setup.apply(c);
  EXPECT_FALSE(r.affinity);
  EXPECT_TRUE(r.stack_prefaulted);
  EXPECT_EQ(r.warnings, 1);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find("CPU 1023"), std::string::npos) << lines[0];
}

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kAddressSanitized = true;  // ASan and TSan reserve their shadow memory with mappings of their own
#else
constexpr bool kAddressSanitized = false;
#endif

TEST(rt_RtSetup, WithoutPrivilegeItRunsOnWithOneWarningPerMissingFeature) {
  if (kAddressSanitized)
    GTEST_SKIP() << "under a sanitizer mlockall() in the unprivileged child does not fail as on a plain "
                    "build (the runtime's shadow mappings); the plain build (the dev preset CI runs) checks this";
  // In a child process that has given up its privileges (as root: setuid to nobody, RLIMIT_RTPRIO and
  // RLIMIT_MEMLOCK at 0), SCHED_FIFO, mlockall and /dev/cpu_dma_latency are refused. Set-up must report
  // one line for each, and the loop must still run its cycles.
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(fds[0]);
    const rlimit zero{0, 0};
    ::setrlimit(RLIMIT_RTPRIO, &zero);
    ::setrlimit(RLIMIT_MEMLOCK, &zero);
    if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(3);
    std::vector<std::string> lines;
    RunnerConfig c = quiet_config(1'000'000, 5);
    c.rt.priority = 80;
    c.rt.lock_memory = true;
    c.rt.hold_cpu_dma_latency = true;
    c.rt.warn = &collect;
    c.rt.warn_context = &lines;
    ScriptedTask task({}, std::chrono::milliseconds(0));
    FixedRateRunner runner(c, task);
    const RtSetupReport r = runner.prepare();
    std::atomic<bool> stop{false};
    runner.loop(stop);
    std::string out = std::to_string(r.warnings) + " " + (r.fifo ? "1" : "0") + (r.memory_locked ? "1" : "0") +
                      (r.cpu_dma_latency ? "1" : "0") + " " + std::to_string(runner.stats().cycles.load()) + "\n";
    for (const auto& l : lines) out += l + "\n";
    if (::write(fds[1], out.data(), out.size()) != static_cast<ssize_t>(out.size())) ::_exit(4);
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string got;
  char buf[1024];
  ssize_t n = 0;
  while ((n = ::read(fds[0], buf, sizeof buf)) > 0) got.append(buf, static_cast<std::size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "child status " << status;

  // "<warnings> <fifo><mlock><dma> <cycles>" then one warning per line.
  EXPECT_EQ(got.rfind("3 000 5\n", 0), 0u) << got;
  EXPECT_NE(got.find("SCHED_FIFO priority 80 refused"), std::string::npos) << got;
  EXPECT_NE(got.find("mlockall(MCL_CURRENT|MCL_FUTURE) refused"), std::string::npos) << got;
  EXPECT_NE(got.find("/dev/cpu_dma_latency not held"), std::string::npos) << got;
  EXPECT_NE(got.find("EPERM"), std::string::npos) << got;
}

TEST(rt_LoopSummary, FormatsCountersAndPercentiles) {
  ScriptedTask task({}, 0ms);
  auto runner = std::make_unique<FixedRateRunner>(quiet_config(1'000'000, 10), task);
  std::atomic<bool> stop{false};
  runner->run(stop);
  const TimingSnapshot s = snapshot(runner->stats());
  EXPECT_EQ(s.cycles, 10u);
  EXPECT_EQ(s.period_ns, 1'000'000);
  EXPECT_LE(s.wake_latency.p50_ns, s.wake_latency.p99_ns);
  EXPECT_LE(s.wake_latency.p99_ns, s.wake_latency.p999_ns);
  EXPECT_LE(s.wake_latency.p999_ns, s.wake_latency.max_ns);
  const std::string text = format_summary(s, 7);
  EXPECT_NE(text.find("loop: 10 cycles at 1000 Hz"), std::string::npos) << text;
  EXPECT_NE(text.find("telemetry dropped 7"), std::string::npos) << text;
  EXPECT_NE(text.find("wake-up latency [us]: p50 "), std::string::npos) << text;
  EXPECT_NE(text.find("compute time [us]: p50 "), std::string::npos) << text;
}

}  // namespace
}  // namespace ema::firmware::rt
