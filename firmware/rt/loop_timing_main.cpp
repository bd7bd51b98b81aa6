// ema-loop-timing: runs the fixed-rate runner for a while and prints its wake-up latency percentiles.
//
//   ema-loop-timing [--seconds S] [--rate HZ] [--priority P] [--cpu N] [--work-us US] [--no-mlock]
//
// Each cycle optionally spins for --work-us (a control step is a few microseconds) and pushes a small
// record through the telemetry ring to a logger thread that discards it, as the controller does.
// scripts/loop-timing.sh runs it next to cyclictest and compares the figures.
#include "firmware/rt/fixed_rate_runner.hpp"
#include "firmware/rt/loop_summary.hpp"
#include "firmware/rt/spsc_ring.hpp"
#include "firmware/rt/stop_signal.hpp"
#include "firmware/rt/telemetry_logger.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

namespace rt = ema::firmware::rt;

struct TimingRecord {
  std::int64_t t_ns = 0;
  std::int64_t wake_latency_ns = 0;
};

/// Spins for the configured work, hands a record to the logger, and ends the run at its deadline (like
/// cyclictest -D: a duration, whatever the number of cycles it holds).
class SpinTask final : public rt::CycleTask {
 public:
  SpinTask(std::int64_t work_ns, std::int64_t duration_ns, std::atomic<bool>& stop,
           rt::SpscRing<TimingRecord, 1024>& ring)
      : work_ns_(work_ns), duration_ns_(duration_ns), stop_(stop), ring_(ring) {}
  void cycle(const rt::CycleInfo& info) override {
    if (info.index == 0) end_ns_ = info.scheduled_ns + duration_ns_;
    if (info.now_ns >= end_ns_) stop_.store(true, std::memory_order_release);
    if (work_ns_ > 0) {
      while (rt::monotonic_now_ns() - info.now_ns < work_ns_) {
      }
    }
    (void)ring_.try_push(TimingRecord{info.now_ns, info.wake_latency_ns});
  }

 private:
  std::int64_t work_ns_;
  std::int64_t duration_ns_;
  std::int64_t end_ns_ = 0;
  std::atomic<bool>& stop_;
  rt::SpscRing<TimingRecord, 1024>& ring_;
};

class DiscardWriter final : public rt::RecordWriter<TimingRecord> {
 public:
  void write(const TimingRecord&) override {}
};

int usage(const char* msg) {
  std::fprintf(stderr,
               "ema-loop-timing: %s\nusage: ema-loop-timing [--seconds S] [--rate HZ] [--priority 0..99] "
               "[--cpu N] [--work-us US] [--no-mlock]\n",
               msg);
  return 2;
}

double us(std::int64_t ns) { return static_cast<double>(ns) / 1e3; }

}  // namespace

int main(int argc, char** argv) {
  double seconds = 10.0;
  double rate_hz = 1000.0;
  double work_us = 0.0;
  rt::RunnerConfig cfg;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    const char* v = nullptr;
    if (a == "--no-mlock") {
      cfg.rt.lock_memory = false;
      continue;
    }
    if (a == "--help" || a == "-h") return usage("fixed-rate loop wake-up latency");
    if ((v = value()) == nullptr) return usage(("missing value after " + a).c_str());
    char* end = nullptr;
    const double x = std::strtod(v, &end);
    if (end == v || *end != '\0') return usage(("not a number: " + a + " " + v).c_str());
    if (a == "--seconds") seconds = x;
    else if (a == "--rate") rate_hz = x;
    else if (a == "--priority") cfg.rt.priority = static_cast<int>(x);
    else if (a == "--cpu") cfg.rt.cpu = static_cast<int>(x);
    else if (a == "--work-us") work_us = x;
    else return usage(("unknown option " + a).c_str());
  }
  if (!(seconds > 0.0 && seconds <= 86400.0)) return usage("--seconds must be in (0, 86400]");
  if (!(rate_hz >= 1.0 && rate_hz <= 100000.0)) return usage("--rate must be in [1, 100000]");
  cfg.period_ns = static_cast<std::int64_t>(1e9 / rate_hz + 0.5);
  cfg.overrun_fault_count = 1000;  // a measurement, not a controller: never stop on overruns
  if (const auto err = cfg.validate()) return usage(err->c_str());

  static rt::SpscRing<TimingRecord, 1024> ring;
  DiscardWriter writer;
  rt::TelemetryLogger<TimingRecord, 1024> logger(ring, writer);
  logger.start();  // before the real-time set-up, so it does not inherit SCHED_FIFO

  static std::atomic<bool> stop{false};
  SpinTask task(static_cast<std::int64_t>(work_us * 1e3), static_cast<std::int64_t>(seconds * 1e9), stop, ring);
  rt::StopSignals signals(stop);
  auto* runner = new rt::FixedRateRunner(cfg, task);  // about 160 KB of histograms: not on the stack
  const rt::RtSetupReport setup = runner->prepare();
  std::printf("setup: fifo=%d priority=%d mlockall=%d stack_prefaulted=%d affinity=%d cpu_dma_latency=%d\n",
              setup.fifo ? 1 : 0, cfg.rt.priority, setup.memory_locked ? 1 : 0, setup.stack_prefaulted ? 1 : 0,
              setup.affinity ? 1 : 0, setup.cpu_dma_latency ? 1 : 0);
  std::fflush(stdout);
  runner->loop(stop);
  logger.stop();

  const rt::TimingSnapshot s = rt::snapshot(runner->stats());
  std::fputs(rt::format_summary(s, ring.dropped()).c_str(), stdout);
  std::printf("wake_latency_us p50=%.0f p99=%.0f p99.9=%.0f max=%.1f\n", us(s.wake_latency.p50_ns),
              us(s.wake_latency.p99_ns), us(s.wake_latency.p999_ns), us(s.wake_latency.max_ns));
  delete runner;
  return 0;
}
