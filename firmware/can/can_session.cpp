#include "firmware/can/can_session.hpp"

#include "control/control_stack.hpp"
#include "drivers/can/can_coil_bus.hpp"
#include "firmware/can/link_summary.hpp"
#include "firmware/can/operator_joystick.hpp"
#include "firmware/can/position_wiring.hpp"
#include "firmware/can/timing_log.hpp"
#include "firmware/controller_loop.hpp"
#include "firmware/csv_log.hpp"
#include "firmware/rt/csv_record_writer.hpp"
#include "firmware/rt/fixed_rate_runner.hpp"
#include "firmware/rt/loop_summary.hpp"
#include "firmware/rt/monotonic_clock.hpp"
#include "firmware/rt/ring_telemetry_sink.hpp"
#include "firmware/rt/stop_signal.hpp"
#include "firmware/rt/telemetry_logger.hpp"
#include "firmware/run_summary.hpp"
#include "firmware/service/service_notifier.hpp"
#include "firmware/telemetry/telemetry_publisher.hpp"
#include "firmware/wiring.hpp"

#include <atomic>
#include <cstdio>
#include <exception>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace ema::firmware::can {
namespace {

std::atomic<bool> g_stop{false};  ///< set by SIGINT/SIGTERM (rt::StopSignals) or by the run's own end

/// The logger thread's end of the telemetry ring: the exit summary, the CSV and the live telemetry stream
/// (docs/telemetry.md), which only this thread publishes. On the board there is no
/// truth: the summary's error is against the estimate, and the log's truth columns are empty
/// (rt::CsvRecordWriter; ema-bench-sim logs the truth of an emulated bench).
class SummaryAndLogWriter final : public rt::RecordWriter<hal::TelemetryRecord> {
 public:
  SummaryAndLogWriter(SummaryAccumulator& summary, CsvLog* log, TelemetryPublisher* publisher,
                      const rt::TelemetryRing& ring)
      : summary_(summary), publisher_(publisher), ring_(ring) {
    if (log) csv_.emplace(*log);
  }
  void write(const hal::TelemetryRecord& r) override {
    summary_.add(r, r.y_m);
    if (csv_) csv_->write(r);
    if (publisher_) publisher_->publish(r, ring_.dropped());
  }

 private:
  SummaryAccumulator& summary_;
  TelemetryPublisher* publisher_;
  const rt::TelemetryRing& ring_;
  std::optional<rt::CsvRecordWriter> csv_;
};


/// One run on the CAN HAL: set up in the constructor (what cannot be opened throws, naming it), run()
/// paces the loop on the fixed-rate runner, finish() commands the safe state and reports.
class Session final : public rt::CycleTask {
 public:
  Session(const ControllerConfig& cfg, const CanRunOptions& options);

  /// Runs until SIGINT/SIGTERM, [can] run_duration_s, or drivers that never answered.
  void run();
  /// The shutdown cycle (zero current, NMT stop), the logs flushed, the summary printed. The exit status.
  int finish();

  /// One cycle of the fixed-rate runner (the real-time thread): the loop, the run's own end, and the
  /// start-up limit on drivers that never answer (a clear error, not an endless wait). After an operator
  /// reset the loop waits for the restarted drivers again, with zero current, for as long as they take.
  void cycle(const rt::CycleInfo&) override;
  void on_overrun_fault(const rt::CycleInfo&) override { loop_->report_overrun_fault(); }
  /// The drivers did not all answer within [can] driver_wait_s: the run could not start.
  bool drivers_missing() const { return drivers_missing_; }

 private:
  void report_missing_drivers();

  const ControllerConfig& cfg_;
  const CanRunOptions& options_;
  const std::int64_t epoch_ns_ = rt::monotonic_now_ns();
  const std::int64_t epoch_realtime_ns_ = rt::realtime_at_ns(epoch_ns_);
  rt::MonotonicClock clock_{epoch_ns_};  // loop time from the run's start: scripted inputs start at 0
  PositionWiring position_;
  EvdevView evdev_;
  std::unique_ptr<hal::Joystick> joystick_;
  std::optional<CsvLog> log_;
  std::optional<TimingLog> timing_;
  std::unique_ptr<drivers::can::CanCoilBus> bus_;
  std::optional<rt::StopSignals> signals_;
  hal::Watchdog watchdog_;
  std::unique_ptr<control::StateEstimator> estimator_;
  std::optional<control::ControlStack> stack_;
  std::optional<control::ReferenceShaper> shaper_;
  std::optional<SummaryAccumulator> summary_;
  std::unique_ptr<rt::TelemetryRing> ring_ = std::make_unique<rt::TelemetryRing>();
  rt::RingTelemetrySink<rt::kTelemetryRingCapacity> telemetry_{*ring_};
  std::unique_ptr<TelemetryPublisher> publisher_;  ///< empty when [telemetry] enabled = false
  std::optional<SummaryAndLogWriter> writer_;
  std::optional<rt::TelemetryLogger<hal::TelemetryRecord, rt::kTelemetryRingCapacity>> logger_;
  std::optional<ControllerLoop> loop_;
  std::optional<rt::FixedRateRunner> runner_;
  service::LoopProgress progress_;  ///< published every cycle for the service manager's notifier
  std::optional<service::ServiceNotifier> notifier_;
  std::int64_t end_ns_ = -1;  ///< [ns] loop time to stop at; -1 = until SIGINT/SIGTERM
  bool started_ = false;      ///< the drivers all answered once (the start-up limit no longer applies)
  bool drivers_missing_ = false;
};

Session::Session(const ControllerConfig& cfg, const CanRunOptions& options) : cfg_(cfg), options_(options) {
  position_ = open_position_source(cfg, epoch_ns_);
  // The operator's device and the log files before the bus: without them nothing may be started.
  joystick_ = make_joystick(cfg, options, clock_, evdev_);
  if (options.log_path) {
    log_.emplace(*options.log_path, cfg.axes, static_cast<int>(cfg.actuation.cols()));
    timing_.emplace(timing_path(*options.log_path), epoch_ns_);
  }
  auto br = drivers::can::CanCoilBus::create(cfg.can.link);
  if (!br.bus) throw std::runtime_error("CAN link refused: " + br.error);
  bus_ = std::move(br.bus);
  signals_.emplace(g_stop);

  estimator_ = make_measurement_estimator(cfg);
  stack_.emplace(make_stack_config(cfg));
  shaper_.emplace(cfg.shaper, cfg.axes, cfg.period_s());
  // Telemetry leaves the loop thread through a lock-free ring; the logger thread (SCHED_OTHER) feeds the
  // summary and the CSV. The loop never waits for it: a full ring drops the record and counts it.
  summary_.emplace(cfg.max_relative_speed_mps, !cfg.stability.stable);
  if (cfg.telemetry.enabled) {
    auto tr = TelemetryPublisher::create(cfg, [this]() -> std::optional<rt::TimingSnapshot> {
      return runner_ ? std::optional<rt::TimingSnapshot>(rt::snapshot(runner_->stats())) : std::nullopt;
    });
    if (!tr.publisher) throw std::runtime_error(cfg.file + ": [telemetry] " + tr.error);
    publisher_ = std::move(tr.publisher);
  }
  writer_.emplace(*summary_, log_ ? &*log_ : nullptr, publisher_.get(), *ring_);
  logger_.emplace(*ring_, *writer_);
  loop_.emplace(make_loop_config(cfg), LoopPorts{clock_, position_.source(), *joystick_, *bus_, *bus_, telemetry_, watchdog_},
                *estimator_, *stack_, *shaper_);
  loop_->set_event_sink(options.events);
  if (cfg.can.run_duration_s > 0) end_ns_ = clock_.now_ns() + static_cast<std::int64_t>(cfg.can.run_duration_s * 1e9);
  runner_.emplace(runner_config(cfg), *this);
}

void Session::cycle(const rt::CycleInfo&) {
  loop_->cycle();
  const SupervisorState st = loop_->state();
  // For the service notifier's thread: relaxed stores, no system call on this thread.
  progress_.state.store(static_cast<std::uint8_t>(st), std::memory_order_relaxed);
  progress_.faults.store(loop_->fault_flags(), std::memory_order_relaxed);
  progress_.cycles.fetch_add(1, std::memory_order_relaxed);
  if (end_ns_ >= 0 && clock_.now_ns() >= end_ns_) g_stop.store(true);
  if (st != SupervisorState::kBoot && st != SupervisorState::kWaitingForDrivers) started_ = true;
  const auto wait_ns = static_cast<std::int64_t>(cfg_.can.driver_wait_s * 1e9);
  if (!started_ && st == SupervisorState::kWaitingForDrivers && clock_.now_ns() > wait_ns) {
    drivers_missing_ = true;
    g_stop.store(true);
  }
}

void Session::run() {
  if (timing_)
    logger_->set_on_poll([this] { timing_->maybe_write(runner_->stats(), ring_->dropped()); });
  logger_->start();
  // READY=1 once the drivers answered, WATCHDOG=1 while the loop cycles (firmware/service/).
  notifier_.emplace(progress_);
  runner_->run(g_stop);
}

void Session::report_missing_drivers() {
  const hal::DriverReport& r = bus_->poll(clock_.now_ns());
  std::fprintf(stderr, "ema-controller: drivers did not all answer within %.3g s ([can] driver_wait_s):",
               cfg_.can.driver_wait_s);
  for (int i = 0; i < r.node_count; ++i) {
    const hal::DriverNodeStatus& n = r.nodes[static_cast<unsigned>(i)];
    if (!n.heartbeat_ok)
      std::fprintf(stderr, " node %u silent;", n.node_id);
    else if (!n.operational)
      // Answering but not operational: e.g. stopped for a fault of its own, which only the operator resets
      // (docs/can-protocol.md, NMT states; error flags there).
      std::fprintf(stderr, " node %u not operational (NMT state 0x%02x, error flags 0x%04x);", n.node_id,
                   static_cast<unsigned>(n.state), static_cast<unsigned>(n.error_flags));
  }
  std::fprintf(stderr, "%s\n", r.interface_down ? " interface down" : "");
}

int Session::finish() {
  if (notifier_) notifier_->stop();  // STOPPING=1: the service manager sees the shutdown begin
  if (drivers_missing_) report_missing_drivers();
  if (rt::StopSignals::received() > 0) summary_->mark_interrupted();
  // Shutdown: the supervisor's shutdown state sends zero current and NMT stop in one last cycle.
  loop_->request_shutdown();
  loop_->cycle();
  const hal::DriverReport& final_report = bus_->poll(clock_.now_ns());
  logger_->stop();  // drains what is left, then flushes
  if (log_) log_->close();
  const rt::TimingSnapshot final_timing = rt::snapshot(runner_->stats());
  if (timing_) timing_->write(final_timing, ring_->dropped());
  const RunSummary summary = summary_->finish();
  if (options_.summary_out) *options_.summary_out = summary;
  std::printf("%s", format_summary(summary).c_str());
  print_link_summary(*bus_, final_report, position_.udp.get(), runner_->stats(), epoch_ns_, epoch_realtime_ns_, evdev_,
                     logger_->written(), loop_->fault_flags(), loop_->state());
  position_.print_summary();
  std::printf("%s", rt::format_summary(final_timing, ring_->dropped()).c_str());
  if (publisher_) std::printf("%s", publisher_->summary_line().c_str());
  if (log_)
    std::printf("log                     %s: %llu rows written, %llu dropped (ring full)\n", options_.log_path->c_str(),
                static_cast<unsigned long long>(log_->rows()), static_cast<unsigned long long>(ring_->dropped()));
  if (timing_) std::printf("timing log              %s\n", timing_->path().c_str());
  std::fflush(stdout);
  if (options_.summary_json_path && !write_summary_json(*options_.summary_json_path, summary))
    std::fprintf(stderr, "ema-controller: cannot write %s\n", options_.summary_json_path->c_str());
  return drivers_missing_ ? 1 : exit_status(summary.verdict);
}

/// A run that could not start leaves no log behind.
void remove_logs(const CanRunOptions& options) {
  if (!options.log_path) return;
  std::remove(options.log_path->c_str());
  std::remove(timing_path(*options.log_path).c_str());
}

}  // namespace

int run_on_can(const ControllerConfig& cfg, const CanRunOptions& options) {
  std::optional<Session> session;
  try {
    session.emplace(cfg, options);
  } catch (const std::exception& e) {
    session.reset();  // closes what it opened
    remove_logs(options);
    std::fprintf(stderr, "ema-controller: %s\n", e.what());
    return 1;
  }
  session->run();
  const int status = session->finish();
  if (session->drivers_missing()) remove_logs(options);
  return status;
}

}  // namespace ema::firmware::can
