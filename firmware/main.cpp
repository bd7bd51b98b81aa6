// ema-controller: the controller executable, and the one place that composes the board's wiring (CAN)
// with the simulation's. On the simulated HAL it runs a scenario in virtual time and prints its summary.
#include "control/tuning.hpp"
#include "drivers/can/bus_load.hpp"
#include "firmware/can/can_session.hpp"
#include "firmware/config/config_reader.hpp"
#include "firmware/config/settings.hpp"
#include "firmware/config/settings_text.hpp"
#include "firmware/csv_log.hpp"
#include "firmware/sim/scenario.hpp"
#include "firmware/sim/sim_session.hpp"
#include "firmware/sim/sim_settings.hpp"
#include "sim_hal/scripted_joystick.hpp"

#include <cstdio>
#include <cstring>
#include <exception>
#include <optional>
#include <string>

namespace {

constexpr int kExitOk = 0;
constexpr int kExitRuntime = 1;
constexpr int kExitUsage = 2;
constexpr int kExitConfig = 3;

void usage(std::FILE* out) {
  std::fputs(
      "usage: ema-controller --scenario FILE [--log FILE.csv] [--allow-unstable] [--quiet]\n"
      "       ema-controller --check-config FILE [--allow-unstable]\n"
      "       ema-controller --settings-table board|sim\n"
      "\n"
      "  --scenario FILE     run the configuration/scenario FILE (TOML) on the HAL it names\n"
      "  --log FILE.csv      write one CSV row per cycle (columns: README.md, section Run log)\n"
      "  --check-config FILE validate FILE completely, print the derived values and every setting as read;\n"
      "                      energizes nothing\n"
      "  --settings-table T  print the settings table of the controller (board) or of [sim] (sim) as Markdown\n"
      "  --allow-unstable    run a tuning that fails the Routh-Hurwitz check (reproduction only)\n"
      "  --quiet             print only the summary\n"
      "\n"
      "exit status: 0 success, 1 run-time failure, 2 usage error, 3 configuration refused\n",
      out);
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
  std::printf("authority at the cap    %.6g m/s largest speed relative to the blood, %.6g m/s^2 largest "
              "acceleration\n", c.max_relative_speed_mps, c.plant.a5 * c.gradient_cap_tpm);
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

}  // namespace

int main(int argc, char** argv) {
  std::optional<std::string> scenario, log_path, check;
  ema::firmware::ConfigOverrides overrides;
  bool quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "ema-controller: %s needs a value\n", name);
        usage(stderr);
        std::exit(kExitUsage);
      }
      return argv[++i];
    };
    if (a == "--scenario" || a == "--config") scenario = value("--scenario");
    else if (a == "--log") log_path = value("--log");
    else if (a == "--check-config") check = value("--check-config");
    else if (a == "--settings-table") {
      const std::string t = value("--settings-table");
      if (t == "board") std::fputs(ema::firmware::settings_markdown(ema::firmware::settings::kBoardSettings).c_str(), stdout);
      else if (t == "sim") std::fputs(ema::firmware::settings_markdown(ema::firmware::settings::kSimSettings).c_str(), stdout);
      else {
        std::fprintf(stderr, "ema-controller: --settings-table %s: expected board or sim\n", t.c_str());
        return kExitUsage;
      }
      return kExitOk;
    }
    else if (a == "--allow-unstable") overrides.allow_unstable = true;
    else if (a == "--quiet") quiet = true;
    else if (a == "--help" || a == "-h") { usage(stdout); return kExitOk; }
    else {
      std::fprintf(stderr, "ema-controller: unknown argument '%s'\n", a.c_str());
      usage(stderr);
      return kExitUsage;
    }
  }
  if (!scenario && !check) {
    std::fprintf(stderr, "ema-controller: give --scenario FILE or --check-config FILE\n");
    usage(stderr);
    return kExitUsage;
  }

  ema::firmware::Scenario cfg;
  try {
    cfg = ema::firmware::load_scenario(check ? *check : *scenario, overrides);
  } catch (const ema::firmware::ConfigError& e) {
    std::fprintf(stderr, "ema-controller: configuration refused: %s\n", e.what());
    return kExitConfig;
  }
  if (check) {
    print_derived(cfg);
    std::printf("settings as read:\n%s", ema::firmware::values_text(cfg.values).c_str());
    std::printf("configuration valid\n");
    return kExitOk;
  }
  if (!quiet) print_derived(cfg);
  if (cfg.hal == ema::firmware::HalKind::kCan) {  // the board's drivers: firmware/can/can_session.hpp
    ema::firmware::can::CanRunOptions options{log_path, {}};
    options.scripted_operator = [&cfg](const ema::hal::Clock& clock) -> std::unique_ptr<ema::hal::Joystick> {
      return std::make_unique<ema::sim::ScriptedJoystick>(clock, cfg.sim.joystick.data(), cfg.sim.joystick.size(),
                                                          cfg.sim.joystick_disconnect_after_s);
    };
    return ema::firmware::can::run_on_can(cfg, options);
  }

  try {
    std::optional<ema::firmware::CsvLog> log;
    if (log_path) log.emplace(*log_path, cfg.axes, static_cast<int>(cfg.actuation.cols()));
    ema::firmware::SimCycleObserver observer;
    if (log) observer = [&log](const ema::firmware::LogRow& row) { log->write(row); };
    const ema::firmware::RunSummary summary = ema::firmware::run_simulation(cfg, observer);
    if (log) log->close();
    std::printf("%s", ema::firmware::format_summary(summary).c_str());
    if (log_path) std::printf("log                     %s\n", log_path->c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ema-controller: %s\n", e.what());
    return kExitRuntime;
  }
  return kExitOk;
}
