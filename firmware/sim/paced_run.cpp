#include "firmware/sim/paced_run.hpp"

#include "firmware/rt/fixed_rate_runner.hpp"
#include "firmware/rt/loop_summary.hpp"
#include "firmware/rt/spsc_ring.hpp"
#include "firmware/rt/telemetry_logger.hpp"
#include "firmware/sim/sim_session.hpp"
#include "firmware/telemetry/telemetry_publisher.hpp"
#include "firmware/wiring.hpp"

#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>

namespace ema::firmware {
namespace {

constexpr std::size_t kRingCapacity = 1024;  // about 1 s of a 1 kHz loop, as on the CAN HAL
using RowRing = rt::SpscRing<LogRow, kRingCapacity>;

/// The logger thread's end: the CSV and the telemetry stream.
class RowWriter final : public rt::RecordWriter<LogRow> {
 public:
  RowWriter(CsvLog* log, TelemetryPublisher* publisher, const RowRing& ring)
      : log_(log), publisher_(publisher), ring_(ring) {}
  void write(const LogRow& row) override {
    if (log_) log_->write(row);
    if (publisher_) publisher_->publish(row.record, ring_.dropped());
  }

 private:
  CsvLog* log_;
  TelemetryPublisher* publisher_;
  const RowRing& ring_;
};

/// One cycle of the runner: one step of the session, until the scenario's duration or a stop request.
class PacedTask final : public rt::CycleTask {
 public:
  PacedTask(SimSession& session, std::int64_t cycles, const std::atomic<bool>& stop, std::atomic<bool>& done)
      : session_(session), cycles_(cycles), stop_(stop), done_(done) {}
  void cycle(const rt::CycleInfo&) override {
    if (stop_.load(std::memory_order_relaxed)) {
      interrupted_ = true;
      done_.store(true, std::memory_order_relaxed);
      return;
    }
    session_.step();
    if (++run_ > cycles_) done_.store(true, std::memory_order_relaxed);
  }
  void on_overrun_fault(const rt::CycleInfo&) override { session_.loop().report_overrun_fault(); }
  bool interrupted() const { return interrupted_; }

 private:
  SimSession& session_;
  std::int64_t cycles_;
  std::int64_t run_ = 0;
  const std::atomic<bool>& stop_;
  std::atomic<bool>& done_;
  bool interrupted_ = false;
};

}  // namespace

PacedRunReport run_paced(const Scenario& cfg, CsvLog* log, const std::atomic<bool>& stop,
                         const SimCycleObserver& on_loop_cycle, hal::EventSink* events) {
  auto ring = std::make_unique<RowRing>();
  // The loop thread only pushes: a full ring drops the row and counts it, the loop never waits.
  SimSession session(cfg, [r = ring.get(), &on_loop_cycle](const LogRow& row) {
    (void)r->try_push(row);
    if (on_loop_cycle) on_loop_cycle(row);
  });
  session.loop().set_event_sink(events);
  std::optional<rt::FixedRateRunner> runner;
  std::unique_ptr<TelemetryPublisher> publisher;
  if (cfg.telemetry.enabled) {
    auto tr = TelemetryPublisher::create(cfg, [&runner]() -> std::optional<rt::TimingSnapshot> {
      return runner ? std::optional<rt::TimingSnapshot>(rt::snapshot(runner->stats())) : std::nullopt;
    });
    if (!tr.publisher) throw std::runtime_error(cfg.file + ": [telemetry] " + tr.error);
    publisher = std::move(tr.publisher);
  }
  RowWriter writer(log, publisher.get(), *ring);
  rt::TelemetryLogger<LogRow, kRingCapacity> logger(*ring, writer);
  std::atomic<bool> done{false};
  PacedTask task(session, static_cast<std::int64_t>(std::llround(cfg.sim.duration_s * cfg.rate_hz)), stop, done);
  runner.emplace(runner_config(cfg), task);
  logger.start();
  runner->run(done);
  if (task.interrupted()) session.interrupt();  // one shutdown cycle: the safe state
  logger.stop();  // drains what is left
  PacedRunReport report;
  report.summary = session.summary();
  report.timing = rt::format_summary(rt::snapshot(runner->stats()), ring->dropped());
  report.rows_dropped = ring->dropped();
  if (publisher) report.telemetry = publisher->summary_line();
  return report;
}

}  // namespace ema::firmware
