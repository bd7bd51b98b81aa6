// ema-controller: the controller executable, and the one place that composes the board's wiring (CAN)
// with the simulation's. On the simulated HAL it runs a scenario in virtual time and prints its summary.
#include "control/tuning.hpp"
#include "drivers/can/bus_load.hpp"
#include "firmware/can/can_session.hpp"
#include "firmware/config/config_reader.hpp"
#include "firmware/config/settings.hpp"
#include "firmware/config/settings_text.hpp"
#include "firmware/csv_log.hpp"
#include "firmware/event_log/event_log.hpp"
#include "firmware/event_log/event_recorder.hpp"
#include "firmware/event_log/event_table.hpp"
#include "firmware/sim/paced_run.hpp"
#include "firmware/sim/scenario.hpp"
#include "firmware/sim/sim_session.hpp"
#include "firmware/sim/sim_settings.hpp"
#include "firmware/rt/stop_signal.hpp"
#include "firmware/system_check/system_check.hpp"
#include "firmware/run_summary.hpp"
#include "sim_hal/scripted_joystick.hpp"

#include <CLI/CLI.hpp>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace {

using ema::firmware::exit_status;
using ema::firmware::Verdict;

constexpr int kExitOk = 0;
constexpr int kExitRuntime = 1;
constexpr int kExitUsage = 2;
constexpr int kExitConfig = 3;

constexpr const char* kExitStatuses =
    "exit status:\n"
    "  0  tracked: every closed-loop cycle within the error the summary states\n"
    "  1  run-time failure: the run could not start (a socket, a device, a log file, drivers that never answered),\n"
    "     the event log could not be written, or --events: the file is missing, not an event log or of another version\n"
    "  2  usage error\n"
    "  3  configuration refused (the message names the file, the line, the key, the value and what is allowed)\n"
    "  4  authority lost: the gradient sat at a limit (the cap or a coil's current limit); the summary says which\n"
    "  5  faulted: a fault latched at some time of the run; the summary says which, when, and where the robot went\n"
    "  6  never armed: no closed-loop cycle; the summary says what arming lacked\n"
    "  7  unstable tuning: the run used a tuning that fails Routh-Hurwitz (--allow-unstable)\n"
    "  8  interrupted: SIGINT/SIGTERM ended the run (zero current, logs flushed, summary printed)\n"
    "with --check-system (one line per check: pass, warn or fail, with the fix):\n"
    "  0  every check passed\n"
    "  9  warnings, no failure: the controller runs as configured; read the warnings\n"
    "  10 a check failed: the controller would not run as configured; energize nothing until it is fixed\n"
    "  (2 usage error, including a configuration of the simulated HAL; 3 configuration refused)\n";

/// What the command line asks for.
struct Request {
  std::optional<std::string> scenario, log_path, summary_json, check, check_system, settings_table;
  std::optional<std::string> event_log;  ///< --event-log: append the run's events to this SQLite file
  std::optional<std::string> events;     ///< --events: print this event log
  ema::firmware::ConfigOverrides overrides;
  bool quiet = false;
  bool realtime = false;  ///< pace the simulated HAL in real time (a live view can watch it)
};

/// Parses the command line; exits with 0 after --help, 2 on a usage error.
Request parse_command_line(int argc, char** argv) {
  Request r;
  CLI::App app{"ema-controller: the EMA coil-driver controller. Runs a scenario on the HAL it names (the\n"
               "simulated HAL in virtual time, or the board's CAN link), or validates a configuration.",
               "ema-controller"};
  app.footer(kExitStatuses);
  auto* scenario = app.add_option("--scenario,--config", r.scenario, "run the configuration/scenario FILE (TOML)")
                       ->type_name("FILE");
  auto* check = app.add_option("--check-config", r.check,
                               "validate FILE completely, print the derived values and every setting as read; "
                               "energizes nothing")
                    ->type_name("FILE");
  auto* system = app.add_option("--check-system", r.check_system,
                                "check this board against FILE before energizing anything: kernel, real-time "
                                "limits, CPUs, the CAN link, the joystick, the position port, the clock")
                     ->type_name("FILE");
  auto* table = app.add_option("--settings-table", r.settings_table,
                               "print the settings table of the controller (board) or of [sim] (sim) as Markdown")
                    ->check(CLI::IsMember({"board", "sim"}));
  app.add_option("--log", r.log_path, "write one CSV row per cycle (columns: README.md, section Run log)")
      ->type_name("FILE.csv")
      ->needs(scenario);
  app.add_option("--event-log", r.event_log,
                 "append the run's events (state changes, faults, resets, configuration, start and stop) to "
                 "the SQLite event log FILE, created when absent (docs/event-log.md)")
      ->type_name("FILE.db")
      ->needs(scenario);
  auto* events = app.add_option("--events", r.events, "print the event log FILE as a table, one line per event")
                     ->type_name("FILE.db");
  app.add_option("--summary-json", r.summary_json, "write the run's summary and verdict as JSON")
      ->type_name("FILE")
      ->needs(scenario);
  app.add_flag("--allow-unstable", r.overrides.allow_unstable,
               "run a tuning that fails the Routh-Hurwitz check (reproduction only; the verdict says so)")
      ->excludes(table);
  app.add_flag("--quiet", r.quiet, "print only the summary")->needs(scenario);
  app.add_flag("--realtime", r.realtime,
               "simulated HAL: run in real time on the board's fixed-rate runner and publish the telemetry "
               "stream ([telemetry], docs/telemetry.md) for ema-monitor")
      ->needs(scenario);
  scenario->excludes(check)->excludes(system)->excludes(table)->excludes(events);
  check->excludes(system)->excludes(table)->excludes(events);
  system->excludes(table)->excludes(events);
  table->excludes(events);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    std::exit(kExitOk);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "ema-controller: %s\nrun ema-controller --help for the options\n", e.what());
    std::exit(kExitUsage);
  }
  if (!r.scenario && !r.check && !r.check_system && !r.settings_table && !r.events) {
    std::fprintf(stderr, "ema-controller: give --scenario FILE, --check-config FILE, --check-system FILE, "
                         "--events FILE or --settings-table board|sim\n"
                         "run ema-controller --help for the options\n");
    std::exit(kExitUsage);
  }
  return r;
}

void print_derived(const ema::firmware::Scenario& c) {
  const auto& p = c.plant;
  std::printf("configuration           %s%s%s\n", c.file.c_str(), c.name.empty() ? "" : " - ", c.name.c_str());
  std::printf("plant a1..a5            a1 = %.6g 1/s, a2 = %.6g 1/m, a3 = %.6g 1/m, a4 = %.6g (s/m)^0.5, "
              "a5 = %.6g m/(s^2 T/m)\n", p.a1, p.a2, p.a3, p.a4, p.a5);
  std::printf("gains                   tau1 = %.6g s, tau2 = %.6g s^2, Kc = %.6g, Ki = %.6g 1/s (%s rule)\n",
              c.gains.tau1_s, c.gains.tau2_s2, c.gains.kc, c.gains.ki_per_s,
              c.tuning.rule == ema::control::IntegralRule::kImc ? "IMC" : "paper literal");
  const auto poles = ema::control::closed_loop_poles(c.gains);
  std::printf("closed-loop poles       ");
  for (int i = 0; i < 3; ++i) std::printf("%s%.5g%+.5gi 1/s", i ? ", " : "", poles.re[i], poles.im[i]);
  std::printf("\nRouth-Hurwitz           tau1 (1 + Kc) = %.6g vs tau2 Ki = %.6g: %s\n", c.stability.lhs,
              c.stability.rhs, c.stability.stable ? "stable" : "UNSTABLE");
  std::printf("gradient cap            %.6g T/m (hard limit 1e-2 T/m)\n", c.gradient_cap_tpm);
  std::printf("reachable gradient     ");
  for (int k = 0; k < c.axes; ++k) {
    const auto& d = c.reachable.axis[static_cast<std::size_t>(k)].positive;
    std::printf("%s axis %d %.6g T/m (%s)", k ? "," : "", k, d.gradient_tpm,
                d.current_limited() ? ("coil " + std::to_string(d.binding_coil) + " at its current limit").c_str()
                                    : "the cap");
  }
  std::printf("; %.6g T/m in every direction\n", c.reachable.any_direction_tpm);
  std::printf("authority               %.6g m/s largest speed relative to the blood, %.6g m/s^2 largest "
              "acceleration, at %.6g T/m\n",
              c.max_relative_speed_mps, c.plant.a5 * c.reachable_gradient_tpm, c.reachable_gradient_tpm);
  std::printf("reference limits        %.6g m/s, %.6g m/s^2\n", c.shaper.max_speed_mps, c.shaper.max_accel_mps2);
  std::printf("coils                   %d coils for %d axes\n", static_cast<int>(c.actuation.cols()), c.axes);
  std::printf("supervisor              position timeout %.3g s, joystick timeout %.3g s, workspace",
              c.supervisor.position_timeout_s, c.supervisor.joystick_timeout_s);
  for (int k = 0; k < c.axes; ++k)
    std::printf(" [%.4g, %.4g]", c.supervisor.workspace_min_m[k], c.supervisor.workspace_max_m[k]);
  std::printf(" m\n");
  if (c.joystick.present && c.joystick.source == ema::firmware::JoystickSource::kEvdev) {
    const auto& j = c.joystick.evdev;
    std::printf("joystick                evdev %s:", j.device.c_str());
    for (int k = 0; k < c.axes; ++k) {
      const auto& a = j.axes[static_cast<std::size_t>(k)];
      std::printf(" axis %d <- ABS code %d", k, a.code);
      if (a.min) std::printf(" [%d, %d]", *a.min, *a.max);
      else std::printf(" (device calibration)");
      std::printf(" dead zone %.3g%s;", a.dead_zone, a.invert ? " inverted" : "");
    }
    std::printf(" deadman key %d, reset key %d, silence timeout %s, reopened every %s after a loss\n", j.deadman_code,
                j.reset_code,
                j.silence_timeout_ns > 0 ? (std::to_string(j.silence_timeout_ns / 1'000'000) + " ms").c_str() : "off",
                j.reopen_period_ns > 0 ? (std::to_string(j.reopen_period_ns / 1'000'000) + " ms").c_str()
                                       : "never (latched)");
  } else if (c.joystick.present || c.hal == ema::firmware::HalKind::kSim) {
    std::printf("joystick                scripted ([sim.joystick], %zu keyframes)\n", c.sim.joystick.size());
  }
  if (c.can.present) {
    const auto in = c.can.link.bus_load_input();
    std::printf("CAN link                %s, worst-case bus load (bit stuffing included):\n%s",
                c.can.link.interface_name.c_str(),
                ema::drivers::can::format_bus_load(in, ema::drivers::can::compute_bus_load(in)).c_str());
  }
}

/// The run's event log (--event-log, docs/event-log.md): empty without it.
struct RunEvents {
  std::optional<ema::firmware::EventLog> log;
  std::optional<ema::firmware::EventRecorder> recorder;  ///< writes into log; declared after it
  ema::hal::EventSink* sink() { return recorder ? &recorder->sink() : nullptr; }
  void start() {
    if (recorder) recorder->start();
  }
};

/// Opens path for this run and appends its first rows (the configuration, the settings as read, the start).
/// Throws EventLogError naming the file and what is wrong.
void open_events(RunEvents& ev, const std::string& path, const ema::firmware::Scenario& cfg, const Request& r) {
  namespace fw = ema::firmware;
  ev.log.emplace(fw::EventLog::open_for_append(path));
  ev.recorder.emplace(*ev.log);
  ev.recorder->append_now(fw::config_row(cfg.file));
  ev.recorder->append_now(fw::settings_row(fw::values_text(cfg.values), cfg.values.size()));
  const char* hal = cfg.hal == fw::HalKind::kCan ? "can" : r.realtime ? "sim, real time" : "sim, virtual time";
  ev.recorder->append_now(fw::start_row(hal, cfg.name));
}

/// After the run: the writer drained and stopped, the stop row (the verdict and the exit status, or "not
/// started"), the summary line. Returns status, or 1 when the event log could not be written completely.
int finish_events(RunEvents& ev, const ema::firmware::RunSummary* summary, int status) {
  if (!ev.recorder) return status;
  ev.recorder->stop();
  const std::int64_t t_ns = summary ? std::llround(summary->run_s * 1e9) : 0;
  bool ok = ev.recorder->error().empty();
  try {
    ev.recorder->append_now(summary ? ema::firmware::stop_row(t_ns, status, to_string(summary->verdict), summary->reason)
                                    : ema::firmware::stop_row(t_ns, status, "not started",
                                                              "the run could not start (the error before this)"));
  } catch (const ema::firmware::EventLogError& e) {
    std::fprintf(stderr, "ema-controller: %s\n", e.what());
    ok = false;
  }
  std::printf("%s", ev.recorder->summary_line().c_str());
  std::fflush(stdout);
  if (!ev.recorder->error().empty()) std::fprintf(stderr, "ema-controller: %s\n", ev.recorder->error().c_str());
  return ok ? status : kExitRuntime;
}

/// --events FILE: the table, exit 0; a missing, unreadable or foreign file: its error, exit 1.
int print_events(const std::string& path) {
  try {
    const ema::firmware::EventLog log = ema::firmware::EventLog::open_for_reading(path);
    std::fputs(ema::firmware::format_event_table(log.read_all()).c_str(), stdout);
    return kExitOk;
  } catch (const ema::firmware::EventLogError& e) {
    std::fprintf(stderr, "ema-controller: %s\n", e.what());
    return kExitRuntime;
  }
}

/// The scenario on the simulated HAL, in virtual time; SIGINT/SIGTERM end it at a cycle boundary.
int run_simulated(const ema::firmware::Scenario& cfg, const Request& r, RunEvents& ev) {
  std::atomic<bool> stop{false};
  ema::firmware::rt::StopSignals signals(stop);
  std::optional<ema::firmware::CsvLog> log;
  if (r.log_path) log.emplace(*r.log_path, cfg.axes, static_cast<int>(cfg.actuation.cols()));
  ema::firmware::SimCycleObserver observer;
  if (log) observer = [&log](const ema::firmware::LogRow& row) { log->write(row); };
  ema::firmware::RunSummary summary;
  std::uint64_t rows_dropped = 0;  // virtual time: the CSV is written in the loop's own thread, nothing dropped
  ev.start();
  if (r.realtime) {
    const ema::firmware::PacedRunReport report = ema::firmware::run_paced(cfg, log ? &*log : nullptr, stop, {}, ev.sink());
    summary = report.summary;
    rows_dropped = report.rows_dropped;
    if (log) log->close();
    std::printf("%s%s%s", ema::firmware::format_summary(summary).c_str(), report.timing.c_str(),
                report.telemetry.c_str());
  } else {
    summary = ema::firmware::run_simulation(cfg, observer, &stop, {}, ev.sink());
    if (log) log->close();
    std::printf("%s", ema::firmware::format_summary(summary).c_str());
  }
  if (log)
    std::printf("log                     %s: %llu rows written, %llu dropped (ring full)\n", r.log_path->c_str(),
                static_cast<unsigned long long>(log->rows()), static_cast<unsigned long long>(rows_dropped));
  int status = exit_status(summary.verdict);
  if (r.summary_json && !ema::firmware::write_summary_json(*r.summary_json, summary)) {
    std::fprintf(stderr, "ema-controller: cannot write %s\n", r.summary_json->c_str());
    status = kExitRuntime;
  }
  return finish_events(ev, &summary, status);
}

int run_on_can(const ema::firmware::Scenario& cfg, const Request& r, RunEvents& ev) {
  ema::firmware::can::CanRunOptions options;
  options.log_path = r.log_path;
  options.summary_json_path = r.summary_json;
  options.scripted_operator = [&cfg](const ema::hal::Clock& clock) -> std::unique_ptr<ema::hal::Joystick> {
    return std::make_unique<ema::sim::ScriptedJoystick>(clock, cfg.sim.joystick.data(), cfg.sim.joystick.size(),
                                                        cfg.sim.joystick_disconnect_after_s,
                                                        cfg.sim.joystick_disconnect_until_s);
  };
  std::optional<ema::firmware::RunSummary> summary;  // stays empty when the run could not start
  options.events = ev.sink();
  options.summary_out = &summary;
  ev.start();
  const int status = ema::firmware::can::run_on_can(cfg, options);
  return finish_events(ev, summary ? &*summary : nullptr, status);
}

int print_settings_table(const std::string& which) {
  namespace st = ema::firmware::settings;
  std::fputs(ema::firmware::settings_markdown(which == "board" ? std::span<const ema::firmware::Setting* const>(st::kBoardSettings)
                                                               : std::span<const ema::firmware::Setting* const>(st::kSimSettings))
                 .c_str(),
             stdout);
  return kExitOk;
}

/// The board's pre-flight; only a configuration of the CAN HAL names the board's resources.
int check_system(const ema::firmware::Scenario& cfg) {
  if (cfg.hal != ema::firmware::HalKind::kCan) {
    std::fprintf(stderr, "ema-controller: --check-system %s: hal.kind = \"sim\" uses nothing of the board; give the "
                         "configuration the board runs (hal.kind = \"can\")\n", cfg.file.c_str());
    return kExitUsage;
  }
  namespace sc = ema::firmware::system_check;
  const std::vector<sc::CheckLine> lines = sc::check_system(cfg);
  std::printf("check-system            %s%s%s\n%s", cfg.file.c_str(), cfg.name.empty() ? "" : " - ", cfg.name.c_str(),
              sc::format_report(lines).c_str());
  return sc::exit_status(sc::tally(lines));
}

}  // namespace

int main(int argc, char** argv) {
  const Request r = parse_command_line(argc, argv);
  if (r.settings_table) return print_settings_table(*r.settings_table);
  if (r.events) return print_events(*r.events);
  ema::firmware::Scenario cfg;
  try {
    cfg = ema::firmware::load_scenario(r.check ? *r.check : r.check_system ? *r.check_system : *r.scenario,
                                       r.overrides);
  } catch (const ema::firmware::ConfigError& e) {
    std::fprintf(stderr, "ema-controller: configuration refused: %s\n", e.what());
    return kExitConfig;
  }
  if (r.check_system) return check_system(cfg);
  std::vector<std::string> warnings = cfg.preflight_warnings;
  if (!cfg.stability.stable)
    warnings.push_back(cfg.file + ": tuning: it fails the Routh-Hurwitz check and runs only under --allow-unstable: "
                       "the verdict will be \"unstable tuning\"");
  if (r.check) {
    print_derived(cfg);
    std::printf("settings as read:\n%s", ema::firmware::values_text(cfg.values).c_str());
    for (const auto& w : warnings) std::printf("warning: %s\n", w.c_str());
    if (warnings.empty()) std::printf("configuration valid\n");
    else std::printf("configuration valid, with %zu warning%s\n", warnings.size(), warnings.size() == 1 ? "" : "s");
    return kExitOk;
  }
  for (const auto& w : warnings) std::fprintf(stderr, "ema-controller: warning: %s\n", w.c_str());
  if (!r.quiet) print_derived(cfg);
  // The board's drivers (firmware/can/can_session.hpp), or the simulated HAL.
  if (r.realtime && cfg.hal == ema::firmware::HalKind::kCan) {
    std::fprintf(stderr, "ema-controller: --realtime paces the simulated HAL; %s runs the CAN HAL (hal.kind = "
                         "\"can\"), which always runs in real time\n", cfg.file.c_str());
    return kExitUsage;
  }
  RunEvents ev;
  if (r.event_log) {
    try {
      open_events(ev, *r.event_log, cfg, r);
    } catch (const ema::firmware::EventLogError& e) {
      std::fprintf(stderr, "ema-controller: %s\n", e.what());
      return kExitRuntime;
    }
  }
  try {
    return cfg.hal == ema::firmware::HalKind::kCan ? run_on_can(cfg, r, ev) : run_simulated(cfg, r, ev);
  } catch (const std::exception& e) {
    // What could not be set up (a log file, the real-time runner): the event log still gets its stop row.
    std::fprintf(stderr, "ema-controller: %s\n", e.what());
    return finish_events(ev, nullptr, kExitRuntime);
  }
}
