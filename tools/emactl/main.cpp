// emactl: bench commissioning of the coil drivers before the first closed loop: scan, monitor,
// coil-test, wiring-check, calibrate, decode. Every subcommand reads the bench configuration the
// controller reads (--config FILE), takes --interface, prints a table (or --json) and exits non-zero on a
// failed check. README.md, "Commissioning a bench", gives the order of the commands.
#include "tools/emactl/bus_session.hpp"
#include "tools/emactl/calibrate.hpp"
#include "tools/emactl/coil_commands.hpp"
#include "tools/emactl/context.hpp"
#include "tools/emactl/decode.hpp"
#include "tools/emactl/monitor.hpp"
#include "tools/emactl/scan.hpp"

#include <CLI/CLI.hpp>

#include <iostream>

namespace {

using namespace ema::tools::emactl;

constexpr const char* kExitStatuses =
    "Exit status: 0 pass; 1 a check failed or a result was refused; 2 usage error (an energizing command\n"
    "without --arm included); 3 configuration refused; 4 the interface, the tracker port or a file could not\n"
    "be used; 5 refused or stopped by a safety rule (another controller on the bus, an emergency, a node\n"
    "leaving operational, the energized-time bound); 8 SIGINT or SIGTERM (zero setpoints, then NMT stop).";

constexpr const char* kSafety =
    "Energizing commands (coil-test, wiring-check, calibrate) need --arm and refuse to run while another\n"
    "controller's heartbeat or SYNC is on the bus. Every setpoint is clamped to --limit (default 0.5 A, never\n"
    "above the coil's current_limit_a), changes beyond --step are ramped at --ramp, and the total energized\n"
    "time is bounded by --max-energized-s. On the end, an error, a failed check, SIGINT or SIGTERM: zero\n"
    "setpoints from the next cycle, then NMT stop. Setpoints, SYNC and the controller heartbeat come from\n"
    "the command's own thread only, so the drivers' watchdog de-energizes the coils if emactl dies.";

void add_limits(CLI::App* c, EnergizeLimits& l, bool& arm) {
  c->add_flag("--arm", arm, "allow this command to energize coils");
  c->add_option("--limit", l.limit_a, "commissioning current limit [A], reduced to each coil's current_limit_a")
      ->check(CLI::Range(0.0, 100.0))->capture_default_str();
  c->add_option("--step", l.step_a, "largest setpoint change applied at once [A]; larger ones are ramped")
      ->check(CLI::Range(0.0, 100.0))->capture_default_str();
  c->add_option("--ramp", l.ramp_a_per_s, "ramp rate of larger changes [A/s]")->check(CLI::Range(1e-3, 1e4))->capture_default_str();
  c->add_option("--max-energized-s", l.max_energized_s, "bound on the total energized time [s]")
      ->check(CLI::Range(0.01, 3600.0))->capture_default_str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"emactl: commission the coil drivers of an EMA bench (scan, monitor, coil-test, wiring-check,\n"
               "calibrate, decode) with the controller's configuration, CAN codec and safety rules."};
  app.footer(std::string(kSafety) + "\n\n" + kExitStatuses);
  app.require_subcommand(1);
  std::string config_path, interface_name;
  bool json = false;
  app.add_option("--config", config_path, "bench configuration (the controller's TOML: [coils], [can], ...)");
  app.add_option("--interface", interface_name, "CAN interface (default: [can] interface)");
  app.add_flag("--json", json, "print JSON for scripts instead of the table");

  ScanOptions scan;
  auto* scan_cmd = app.add_subcommand("scan", "list the nodes on the bus and compare them with the configuration");
  scan_cmd->add_option("--periods", scan.periods, "heartbeat periods to listen for")->check(CLI::Range(1.0, 1000.0))->capture_default_str();
  scan_cmd->add_flag("--start", scan.start, "NMT start the configured nodes, listen with the controller heartbeat (no setpoint: nothing is energized), then NMT stop");
  scan_cmd->footer("Without --start no frame is sent. Fails on a missing, unexpected or duplicated node (two nodes\n"
                   "answering with one ID show as repeated heartbeat counters at twice the rate), a node in the\n"
                   "wrong state or with error flags, E2E failures, a configured channel without status.");

  MonitorOptions mon;
  auto* mon_cmd = app.add_subcommand("monitor", "live decoded view of the bus; never sends");
  mon_cmd->add_option("--refresh", mon.refresh_s, "seconds between views")->check(CLI::Range(0.05, 3600.0))->capture_default_str();
  mon_cmd->add_flag("--once", mon.once, "one view after --refresh seconds, then exit");

  CoilTestOptions ct;
  bool arm = false;
  auto* ct_cmd = app.add_subcommand("coil-test", "energize one coil and check that only its channel follows");
  ct_cmd->add_option("COIL", ct.coil, "coil index (0-based, as in [coils])")->required();
  ct_cmd->add_option("--current", ct.current_a, "test current [A] (signed)")->required();
  ct_cmd->add_option("--duration", ct.duration_s, "hold at the test current [s]")->check(CLI::Range(0.05, 60.0))->capture_default_str();
  add_limits(ct_cmd, ct.limits, arm);
  ct_cmd->footer("Ramps to --current less one --step (at most half of it), settles 0.3 s, steps to --current\n"
                 "(the step whose response is reported: rise time 10-90 % from the STATUS frames, overshoot,\n"
                 "steady error; one count of the status current, 0.01 A by default, limits their resolution),\n"
                 "holds, zeroes.\n"
                 "From half the hold on, another channel above 10 % of the setpoint, the configured channel\n"
                 "below 50 % or at the wrong sign, or any channel beyond 1.2 x the limit fails at once.\n\n" + std::string(kSafety));

  CoilTestOptions wc;
  wc.current_a = 0.2;
  auto* wc_cmd = app.add_subcommand("wiring-check", "coil-test every coil; print the observed map against the configured one");
  wc_cmd->add_option("--current", wc.current_a, "test current [A]")->capture_default_str();
  wc_cmd->add_option("--duration", wc.duration_s, "hold per coil [s]")->check(CLI::Range(0.05, 60.0))->capture_default_str();
  add_limits(wc_cmd, wc.limits, arm);
  wc_cmd->footer("Names swapped channels (two coils each driving the other's configured channel), inverted\n"
                 "polarity, dead channels and a setpoint that drives another channel.\n\n" + std::string(kSafety));

  CalibrateOptions cal;
  std::string probe_csv, output;
  auto* cal_cmd = app.add_subcommand("calibrate", "identify the actuation matrix (still phantom, or --probe CSV)");
  cal_cmd->add_option("--probe", probe_csv, "fit field-probe readings instead: CSV, header, then i0_a..i(n-1)_a,g0_tpm..");
  cal_cmd->add_option("--probe-sigma", cal.probe_sigma_tpm, "1-sigma of the probe's gradient readings [T/m]")->check(CLI::Range(1e-12, 1.0));
  cal_cmd->add_option("--output", output, "write the [coils] TOML snippet here");
  cal_cmd->add_option("--tracker-sigma", cal.tracker_sigma_m, "tracker 1-sigma [m] (default estimator.measurement_sigma_m)")
      ->check(CLI::Range(0.0, 1e-2));
  cal_cmd->add_option("--hold", cal.hold_s, "hold per pattern [s]")->check(CLI::Range(0.05, 60.0))->capture_default_str();
  cal_cmd->add_option("--gradient-share", cal.gradient_share, "share of the gradient cap the patterns may reach")
      ->check(CLI::Range(0.01, 1.0))->capture_default_str();
  add_limits(cal_cmd, cal.limits, arm);
  cal_cmd->footer("Still phantom: Hadamard patterns of +-c on every coil (each followed by its opposite), c inside\n"
                  "every coil's limit and the configured matrix's gradient inside --gradient-share of the cap. Per\n"
                  "pattern the robot's steady velocity v is the least-squares slope of the tracked positions, and\n"
                  "the gradient the plant model needs to hold it, axis by axis: a5 g = -(a1 + a2|v| + a3|v|/(1 + a4 sqrt|v|)) v.\n"
                  "Each axis row is a weighted least-squares fit, covariance (I^T W I)^-1. Refused (no snippet,\n"
                  "exit 1) when the rank is below the axes or chi2 exceeds its 99.9 % point.\n\n" + std::string(kSafety));

  std::string capture;
  auto* dec_cmd = app.add_subcommand("decode", "decode a candump capture to CSV (one row per frame, DBC signal names)");
  dec_cmd->add_option("FILE", capture, "candump -L capture")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : exit_status::kUsage;
  }
  if (dec_cmd->parsed()) return decode_capture(capture, std::cout, std::cerr) ? exit_status::kOk : exit_status::kIo;
  if (config_path.empty()) {
    std::cerr << "emactl: give --config FILE (the bench configuration)\n";
    return exit_status::kUsage;
  }
  Context ctx;
  ctx.config_path = config_path;
  ctx.json = json;
  try {
    ctx.cfg = load_bench_config(config_path);
  } catch (const ema::firmware::ConfigError& e) {
    std::cerr << "emactl: configuration refused: " << e.what() << "\n";
    return exit_status::kConfig;
  }
  ctx.interface_name = interface_name.empty() ? ctx.cfg.can.link.interface_name : interface_name;
  const bool energizing = ct_cmd->parsed() || wc_cmd->parsed() || (cal_cmd->parsed() && probe_csv.empty());
  if (energizing && !arm) {
    std::cerr << "emactl: " << (ct_cmd->parsed() ? "coil-test" : wc_cmd->parsed() ? "wiring-check" : "calibrate")
              << " energizes coils: give --arm\n";
    return exit_status::kUsage;
  }
  if (ct_cmd->parsed() && (ct.coil < 0 || ct.coil >= static_cast<int>(ctx.cfg.can.link.coils.size()))) {
    std::cerr << "emactl: coil-test " << ct.coil << ": no such coil, allowed 0.." << ctx.cfg.can.link.coils.size() - 1 << "\n";
    return exit_status::kUsage;
  }
  for (const CoilTestOptions* o : {&ct, &wc}) {
    if ((o == &ct && !ct_cmd->parsed()) || (o == &wc && !wc_cmd->parsed())) continue;
    if (std::abs(o->current_a) > o->limits.limit_a) {
      std::cerr << "emactl: --current " << o->current_a << ": above the commissioning limit --limit " << o->limits.limit_a << " A\n";
      return exit_status::kUsage;
    }
  }
  if (cal_cmd->parsed()) {
    if (!probe_csv.empty()) {
      if (cal.probe_sigma_tpm <= 0) {
        std::cerr << "emactl: calibrate --probe needs --probe-sigma (the probe's 1-sigma [T/m])\n";
        return exit_status::kUsage;
      }
      cal.probe_csv = probe_csv;
    }
    if (!output.empty()) cal.output = output;
  }
  install_stop_signals();
  try {
    if (scan_cmd->parsed()) return run_scan(ctx, scan);
    if (mon_cmd->parsed()) return run_monitor(ctx, mon);
    if (ct_cmd->parsed()) return run_coil_test(ctx, ct);
    if (wc_cmd->parsed()) return run_wiring_check(ctx, wc);
    if (cal_cmd->parsed()) return run_calibrate(ctx, cal);
  } catch (const std::exception& e) {
    std::cerr << "emactl: " << e.what() << "\n";
    return exit_status::kIo;
  }
  return exit_status::kUsage;
}
