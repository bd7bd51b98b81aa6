// The running loop allocates nothing: a counting global operator new sees every heap allocation made on
// the loop thread between the real-time set-up and the end of the loop, while the logger thread (which
// may allocate) drains the telemetry the loop produces.
#include "firmware/rt/fixed_rate_runner.hpp"
#include "firmware/rt/ring_telemetry_sink.hpp"
#include "firmware/rt/telemetry_logger.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <memory>
#include <new>
#include <thread>
#include <vector>

namespace {
std::atomic<long> g_loop_allocations{0};
thread_local bool t_counting = false;
}  // namespace

void* operator new(std::size_t n) {
  if (t_counting) g_loop_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace ema::firmware::rt {
namespace {

using namespace std::chrono_literals;

/// A loop body shaped like the controller's: fills a telemetry record and hands it to the ring sink;
/// three cycles overrun so that the overrun and fault paths run too.
class TelemetryTask final : public CycleTask {
 public:
  explicit TelemetryTask(hal::TelemetrySink& sink) : sink_(sink) {}
  void cycle(const CycleInfo& info) override {
    record_.t_ns = info.now_ns;
    record_.u_tpm[0] = 1e-9 * static_cast<double>(info.wake_latency_ns);
    record_.fault_flags = info.overrun_fault ? 1u : 0u;
    sink_.record(record_);
    if (info.index >= 20 && info.index < 23) std::this_thread::sleep_for(4ms);
  }
  void on_overrun_fault(const CycleInfo&) override { ++faults; }
  int faults = 0;

 private:
  hal::TelemetrySink& sink_;
  hal::TelemetryRecord record_;
};

class AllocatingWriter final : public RecordWriter<hal::TelemetryRecord> {
 public:
  void write(const hal::TelemetryRecord& r) override { t.push_back(r.t_ns); }
  std::vector<std::int64_t> t;
};

TEST(rt_NoAllocation, TheCounterSeesAllocationsOnACountedThread) {
  const long before = g_loop_allocations.load();
  t_counting = true;
  auto p = std::make_unique<int>(1);
  t_counting = false;
  EXPECT_EQ(g_loop_allocations.load() - before, 1);
}

TEST(rt_NoAllocation, TheRunningLoopAllocatesNothing) {
  auto ring = std::make_unique<TelemetryRing>();
  RingTelemetrySink<kTelemetryRingCapacity> sink(*ring);
  AllocatingWriter writer;
  TelemetryLogger<hal::TelemetryRecord, kTelemetryRingCapacity> logger(*ring, writer);
  logger.start();

  TelemetryTask task(sink);
  RunnerConfig c;
  c.period_ns = 2'000'000;
  c.max_cycles = 200;
  c.rt.priority = 0;
  c.rt.lock_memory = false;
  c.rt.hold_cpu_dma_latency = false;
  auto runner = std::make_unique<FixedRateRunner>(c, task);
  std::atomic<bool> stop{false};
  long during = -1;
  std::thread loop_thread([&] {
    runner->prepare();
    const long before = g_loop_allocations.load();
    t_counting = true;
    runner->loop(stop);
    t_counting = false;
    during = g_loop_allocations.load() - before;
  });
  loop_thread.join();
  logger.stop();

  EXPECT_EQ(during, 0);
  EXPECT_EQ(runner->stats().cycles.load(), 200u);
  EXPECT_GE(runner->stats().overruns.load(), 3u);
  EXPECT_EQ(task.faults, 1);
  // Everything the loop produced went through the ring to the (allocating) logger thread.
  EXPECT_EQ(writer.t.size() + ring->dropped(), 200u);
}

}  // namespace
}  // namespace ema::firmware::rt
