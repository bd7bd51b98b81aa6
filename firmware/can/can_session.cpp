#include "firmware/can/can_session.hpp"

#include "control/control_stack.hpp"
#include "control/estimation/ekf_state_estimator.hpp"
#include "control/model_observer.hpp"
#include "drivers/can/can_coil_bus.hpp"
#include "drivers/input/evdev_joystick.hpp"
#include "drivers/input/reopening_joystick.hpp"
#include "drivers/udp/udp_position_source.hpp"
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
#include "firmware/wiring.hpp"

#include <time.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>

namespace ema::firmware::can {
namespace {

std::atomic<bool> g_stop{false};  ///< set by SIGINT/SIGTERM (rt::StopSignals) or by the run's own end

/// The logger thread's end of the telemetry ring: the exit summary and the CSV. On the board there is no
/// truth: the summary's error is against the estimate, and the log's truth columns are empty
/// (rt::CsvRecordWriter; ema-bench-sim logs the truth of an emulated bench).
class SummaryAndLogWriter final : public rt::RecordWriter<hal::TelemetryRecord> {
 public:
  SummaryAndLogWriter(SummaryAccumulator& summary, CsvLog* log) : summary_(summary) {
    if (log) csv_.emplace(*log);
  }
  void write(const hal::TelemetryRecord& r) override {
    summary_.add(r, r.y_m);
    if (csv_) csv_->write(r);
  }

 private:
  SummaryAccumulator& summary_;
  std::optional<rt::CsvRecordWriter> csv_;
};

/// The loop's timing as telemetry: one CSV row per second (and one at the end) with the counters and the
/// percentiles of wake-up latency and compute time since start. Written on the logger thread, from the
/// runner's statistics (atomics and histograms that any thread may read).
class TimingLog {
 public:
  TimingLog(const std::string& path, std::int64_t epoch_ns) : path_(path), epoch_ns_(epoch_ns) {
    f_ = std::fopen(path.c_str(), "w");
    if (!f_) throw std::runtime_error("cannot open timing log " + path + ": " + std::strerror(errno));
    std::fputs("t_s,cycles,overruns,slips,skipped,overrun_faults,telemetry_dropped,"
               "wake_p50_us,wake_p99_us,wake_p999_us,wake_max_us,compute_p50_us,compute_p99_us,compute_p999_us,"
               "compute_max_us\n",
               f_);
  }
  ~TimingLog() {
    if (f_) std::fclose(f_);
  }
  TimingLog(const TimingLog&) = delete;
  TimingLog& operator=(const TimingLog&) = delete;

  /// A row if a second has passed since the last one.
  void maybe_write(const rt::LoopStats& stats, std::uint64_t telemetry_dropped) {
    if (rt::monotonic_now_ns() - last_ns_ >= 1'000'000'000) write(rt::snapshot(stats), telemetry_dropped);
  }
  /// A row now.
  void write(const rt::TimingSnapshot& t, std::uint64_t telemetry_dropped) {
    const std::int64_t now = rt::monotonic_now_ns();
    last_ns_ = now;
    const auto us = [](std::int64_t ns) { return static_cast<double>(ns) * 1e-3; };
    std::fprintf(f_, "%.3f,%llu,%llu,%llu,%llu,%llu,%llu,%.1f,%.1f,%.1f,%.1f,%.1f,%.1f,%.1f,%.1f\n",
                 control::to_seconds(now - epoch_ns_), static_cast<unsigned long long>(t.cycles),
                 static_cast<unsigned long long>(t.overruns), static_cast<unsigned long long>(t.slips),
                 static_cast<unsigned long long>(t.skipped), static_cast<unsigned long long>(t.overrun_faults),
                 static_cast<unsigned long long>(telemetry_dropped), us(t.wake_latency.p50_ns),
                 us(t.wake_latency.p99_ns), us(t.wake_latency.p999_ns), us(t.wake_latency.max_ns),
                 us(t.compute.p50_ns), us(t.compute.p99_ns), us(t.compute.p999_ns), us(t.compute.max_ns));
    std::fflush(f_);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::int64_t epoch_ns_;
  std::int64_t last_ns_ = 0;
  std::FILE* f_ = nullptr;
};

/// run.csv -> run.timing.csv
std::string timing_path(const std::string& log_path) {
  const std::string ext = ".csv";
  const bool has_ext = log_path.size() > ext.size() && log_path.compare(log_path.size() - ext.size(), ext.size(), ext) == 0;
  return (has_ext ? log_path.substr(0, log_path.size() - ext.size()) : log_path) + ".timing.csv";
}

/// What the exit summary reports of the operator's evdev device; both null for a scripted operator.
struct EvdevView {
  const drivers::input::EvdevJoystick* latched = nullptr;        ///< reopen_period_s = 0
  const drivers::input::ReopeningJoystick* reopening = nullptr;  ///< opened again after a loss
  const drivers::input::EvdevJoystick* device() const { return reopening ? &reopening->device() : latched; }
};

/// The operator's joystick as [joystick] configures it: the evdev device (opened again after a loss unless
/// reopen_period_s = 0), or the scripted operator the executable supplies.
std::unique_ptr<hal::Joystick> make_joystick(const ControllerConfig& cfg, const CanRunOptions& options,
                                             const hal::Clock& clock, EvdevView& view) {
  view = EvdevView{};
  if (cfg.joystick.source == JoystickSource::kEvdev) {
    const drivers::input::JoystickConfig& jc = cfg.joystick.evdev;
    std::unique_ptr<hal::Joystick> js;
    if (jc.reopen_period_ns > 0) {
      auto r = std::make_unique<drivers::input::ReopeningJoystick>(jc, clock, jc.reopen_period_ns);
      view.reopening = r.get();
      js = std::move(r);
    } else {
      auto e = std::make_unique<drivers::input::EvdevJoystick>(jc, clock);
      view.latched = e.get();
      js = std::move(e);
    }
    if (view.device()->deadman_held_at_open())
      std::fprintf(stderr,
                   "ema-controller: warning: %s: the deadman (code %d) is held at start-up; it arms nothing until "
                   "it is released and pressed again\n",
                   cfg.joystick.evdev.device.c_str(), cfg.joystick.evdev.deadman_code);
    return js;
  }
  if (!options.scripted_operator)
    throw std::runtime_error(cfg.joystick.source_where + ": joystick.source = \"scripted\": no operator script");
  std::fprintf(stderr,
               "ema-controller: warning: joystick.source = \"scripted\": [sim.joystick] plays the operator; the "
               "coils arm without a person at the stick (bench tests only)\n");
  return options.scripted_operator(clock);
}

void print_link_summary(const drivers::can::CanCoilBus& bus, const hal::DriverReport& r,
                        const drivers::udp::UdpPositionSource& pos, const rt::LoopStats& timing, std::int64_t epoch_ns,
                        std::int64_t epoch_realtime_ns, const EvdevView& view,
                        std::uint64_t telemetry_written, std::uint32_t fault_flags, SupervisorState state) {
  const auto& rx = bus.supervisor().counters();
  const auto& sock = bus.socket().counters();
  const hal::PositionSourceStats ps = pos.stats();
  const auto& pc = pos.counters();
  std::printf("hal                     can %s\n", bus.socket().interface_name().c_str());
  // Both clocks at the epoch, so a capture stamped on CLOCK_REALTIME (candump) joins the log's loop time.
  std::printf("loop epoch              %lld ns CLOCK_MONOTONIC, %lld ns CLOCK_REALTIME\n",
              static_cast<long long>(epoch_ns), static_cast<long long>(epoch_realtime_ns));
  std::printf("loop state              %s, fault flags 0x%x\n", to_string(state), fault_flags);
  std::printf("loop overruns           %llu, slips %llu\n",
              static_cast<unsigned long long>(timing.overruns.load()),
              static_cast<unsigned long long>(timing.slips.load()));
  std::printf("can e2e_rejected        %llu (wrong crc %llu, repeated %llu, wrong sequence %llu, lost %llu)\n",
              static_cast<unsigned long long>(r.e2e_rejected), static_cast<unsigned long long>(rx.e2e_wrong_crc),
              static_cast<unsigned long long>(rx.e2e_repeated),
              static_cast<unsigned long long>(rx.e2e_wrong_sequence), static_cast<unsigned long long>(rx.e2e_lost));
  std::printf("can rx                  %llu frames, %llu unknown, %llu wrong length, %llu emergencies\n",
              static_cast<unsigned long long>(rx.frames), static_cast<unsigned long long>(rx.unknown_id),
              static_cast<unsigned long long>(rx.wrong_length), static_cast<unsigned long long>(rx.emergencies));
  std::printf("can tx                  %llu frames, %llu queue full, %llu errors\n",
              static_cast<unsigned long long>(sock.tx_frames), static_cast<unsigned long long>(sock.tx_queue_full),
              static_cast<unsigned long long>(sock.tx_errors));
  std::printf("can link                bus_off %d, interface_down %d\n", r.bus_off ? 1 : 0, r.interface_down ? 1 : 0);
  for (int i = 0; i < r.node_count; ++i) {
    const hal::DriverNodeStatus& n = r.nodes[static_cast<unsigned>(i)];
    std::printf("driver node %-3u         heartbeat_ok %d, emergency %d (0x%04x), state 0x%02x, flags 0x%04x\n",
                n.node_id, n.heartbeat_ok ? 1 : 0, n.emergency ? 1 : 0, n.emergency_code, n.state, n.error_flags);
  }
  std::printf("position                %llu received, %llu malformed, %llu non-finite, %llu duplicate, "
              "%llu reordered, %llu superseded\n",
              static_cast<unsigned long long>(ps.received), static_cast<unsigned long long>(ps.rejected_malformed),
              static_cast<unsigned long long>(ps.rejected_non_finite),
              static_cast<unsigned long long>(ps.rejected_duplicate),
              static_cast<unsigned long long>(ps.rejected_reordered), static_cast<unsigned long long>(pc.superseded));
  if (const drivers::input::EvdevJoystick* evdev = view.device()) {
    // Counters of the device in use at exit (after a reopen, of the newest one).
    const drivers::input::InputCounters ic = evdev->counters();
    std::printf("joystick                evdev, %s, %llu events, %llu frames, %llu drops, %llu resyncs",
                evdev->disconnect_reason() == drivers::input::Disconnect::kNone
                    ? "connected"
                    : drivers::input::to_string(evdev->disconnect_reason()),
                static_cast<unsigned long long>(ic.events), static_cast<unsigned long long>(ic.frames),
                static_cast<unsigned long long>(ic.drops), static_cast<unsigned long long>(ic.resyncs));
    if (view.reopening)
      std::printf(", %llu reopens (%llu attempts failed)",
                  static_cast<unsigned long long>(view.reopening->reopens()),
                  static_cast<unsigned long long>(view.reopening->failed_attempts()));
    std::printf("\n");
  } else {
    std::printf("joystick                scripted ([sim.joystick])\n");
  }
  std::printf("telemetry               %llu records written\n",
              static_cast<unsigned long long>(telemetry_written));
}

int run(const ControllerConfig& cfg, const CanRunOptions& options);

}  // namespace

int run_on_can(const ControllerConfig& cfg, const CanRunOptions& options) {
  try {
    return run(cfg, options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ema-controller: %s\n", e.what());
    return 1;
  }
}

namespace {

int run(const ControllerConfig& cfg, const CanRunOptions& options) {
  const std::int64_t period_ns = loop_period_ns(cfg);
  const std::int64_t epoch_ns = rt::monotonic_now_ns();
  const std::int64_t epoch_realtime_ns = rt::realtime_at_ns(epoch_ns);
  rt::MonotonicClock clock(epoch_ns);  // loop time from the run's start: scripted inputs start at 0

  drivers::udp::UdpSourceOptions uo;
  uo.bind_address = cfg.can.position_bind;
  uo.port = cfg.can.position_port;
  uo.axes = cfg.axes;
  uo.tracker_to_loop_offset_ns = epoch_ns;  // one host: both sides stamp with CLOCK_MONOTONIC
  auto pr = drivers::udp::UdpPositionSource::create(uo);
  if (!pr.source) {
    std::fprintf(stderr, "ema-controller: %s\n", pr.error.c_str());
    return 1;
  }
  // The operator's device and the log files before the bus: without them nothing may be started.
  EvdevView evdev;
  std::unique_ptr<hal::Joystick> joystick = make_joystick(cfg, options, clock, evdev);
  std::optional<CsvLog> log;
  std::optional<TimingLog> timing;
  if (options.log_path) {
    log.emplace(*options.log_path, cfg.axes, static_cast<int>(cfg.actuation.cols()));
    timing.emplace(timing_path(*options.log_path), epoch_ns);
  }
  auto br = drivers::can::CanCoilBus::create(cfg.can.link);
  if (!br.bus) {
    std::fprintf(stderr, "ema-controller: CAN link refused: %s\n", br.error.c_str());
    return 1;
  }
  drivers::udp::UdpPositionSource& position = *pr.source;
  drivers::can::CanCoilBus& bus = *br.bus;

  rt::StopSignals signals(g_stop);

  hal::Watchdog watchdog;
  std::unique_ptr<control::StateEstimator> estimator = make_measurement_estimator(cfg);
  control::ControlStack stack(make_stack_config(cfg));
  control::ReferenceShaper shaper(cfg.shaper, cfg.axes, cfg.period_s());
  // Telemetry leaves the loop thread through a lock-free ring; the logger thread (SCHED_OTHER) feeds the
  // summary and the CSV. The loop never waits for it: a full ring drops the record and counts it.
  SummaryAccumulator summary(cfg.max_relative_speed_mps);
  auto ring = std::make_unique<rt::TelemetryRing>();
  rt::RingTelemetrySink<rt::kTelemetryRingCapacity> telemetry(*ring);
  SummaryAndLogWriter writer(summary, log ? &*log : nullptr);
  rt::TelemetryLogger<hal::TelemetryRecord, rt::kTelemetryRingCapacity> logger(*ring, writer);
  ControllerLoop loop(make_loop_config(cfg), LoopPorts{clock, position, *joystick, bus, bus, telemetry, watchdog},
                      *estimator, stack, shaper);

  const std::int64_t end_ns =
      cfg.can.run_duration_s > 0 ? clock.now_ns() + static_cast<std::int64_t>(cfg.can.run_duration_s * 1e9) : -1;
  const std::int64_t wait_ns = static_cast<std::int64_t>(cfg.can.driver_wait_s * 1e9);
  int status = 0;
  bool drivers_missing = false;
  bool started = false;  ///< the drivers all answered once (the start-up limit no longer applies)
  // One cycle of the fixed-rate runner: the loop, the run's own end, and the start-up limit on drivers
  // that never answer (a clear error, not an endless wait). After an operator reset the loop waits for
  // the restarted drivers again, with zero current, for as long as they take. Runs on the real-time thread.
  auto step = [&]() {
    loop.cycle();
    if (end_ns >= 0 && clock.now_ns() >= end_ns) g_stop.store(true);
    const SupervisorState st = loop.state();
    if (st != SupervisorState::kBoot && st != SupervisorState::kWaitingForDrivers) started = true;
    if (!started && st == SupervisorState::kWaitingForDrivers && clock.now_ns() > wait_ns) {
      drivers_missing = true;
      g_stop.store(true);
    }
  };
  using Step = decltype(step);
  struct Task final : rt::CycleTask {
    Task(Step& s, ControllerLoop& l) : body(s), loop(l) {}
    void cycle(const rt::CycleInfo&) override { body(); }
    void on_overrun_fault(const rt::CycleInfo&) override { loop.report_overrun_fault(); }
    Step& body;
    ControllerLoop& loop;
  } task(step, loop);
  rt::RunnerConfig rc;
  rc.period_ns = period_ns;
  rc.overrun_fault_count = cfg.supervisor.overrun_fault_count;
  rc.rt.priority = cfg.runtime.priority;
  rc.rt.lock_memory = cfg.runtime.lock_memory;
  rc.rt.cpu = cfg.runtime.cpu;
  rc.rt.hold_cpu_dma_latency = cfg.runtime.hold_cpu_dma_latency;
  if (auto err = rc.validate()) {
    std::fprintf(stderr, "ema-controller: %s: [runtime] %s\n", cfg.file.c_str(), err->c_str());
    return 1;
  }
  rt::FixedRateRunner runner(rc, task);
  if (timing) logger.set_on_poll([&timing, &ring, &runner] { timing->maybe_write(runner.stats(), ring->dropped()); });
  logger.start();
  runner.run(g_stop);
  if (drivers_missing) {
    const hal::DriverReport& r = bus.poll(clock.now_ns());
    std::fprintf(stderr, "ema-controller: drivers did not all answer within %.3g s ([can] driver_wait_s):",
                 cfg.can.driver_wait_s);
    for (int i = 0; i < r.node_count; ++i)
      if (!r.nodes[static_cast<unsigned>(i)].heartbeat_ok)
        std::fprintf(stderr, " node %u silent;", r.nodes[static_cast<unsigned>(i)].node_id);
    std::fprintf(stderr, "%s\n", r.interface_down ? " interface down" : "");
    status = 1;
  }
  // Shutdown: the supervisor's shutdown state sends zero current and NMT stop in one last cycle.
  loop.request_shutdown();
  loop.cycle();
  const hal::DriverReport& final_report = bus.poll(clock.now_ns());
  logger.stop();  // drains what is left, then flushes
  if (log) log->close();
  const rt::TimingSnapshot final_timing = rt::snapshot(runner.stats());
  if (timing) timing->write(final_timing, ring->dropped());
  std::printf("%s", format_summary(summary.finish()).c_str());
  print_link_summary(bus, final_report, position, runner.stats(), epoch_ns, epoch_realtime_ns, evdev,
                     logger.written(), loop.fault_flags(), loop.state());
  std::printf("%s", rt::format_summary(final_timing, ring->dropped()).c_str());
  if (options.log_path) std::printf("log                     %s\n", options.log_path->c_str());
  if (timing) std::printf("timing log              %s\n", timing->path().c_str());
  std::fflush(stdout);
  return status;
}

}  // namespace
}  // namespace ema::firmware::can
