// ema-soak: the soak run on the simulated HAL (docs/soak.md). Exit status 0 when every invariant held on
// every cycle, 1 when one was violated (the report names it), 2 for a usage or configuration error, 3 when
// SIGINT/SIGTERM ended it early without a violation (the report covers the segments run).
#include "tools/soak/soak_run.hpp"

#include <CLI/CLI.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <exception>
#include <iostream>

int main(int argc, char** argv) {
  ema::soak::SoakOptions o;
  CLI::App app{"The soak run on the simulated HAL: the scenarios in turn with a seeded random schedule of every "
               "fault kind, each followed by an operator reset, every cycle checked (docs/soak.md)."};
  app.add_option("scenarios", o.scenarios, "scenario files, played in turn")->required()->check(CLI::ExistingFile);
  app.add_option("--hours", o.hours, "simulated hours to run, at least")->check(CLI::Range(1e-4, 1e4));
  app.add_option("--seed", o.seed, "seed of the schedule and of the tracker's noise");
  app.add_option("--csv-dir", o.csv_dir, "directory for each segment's CSV while it is checked (removed after)")
      ->check(CLI::ExistingDirectory);
  app.add_option("--memory-reference-hours", o.memory_reference_h,
                 "VmRSS reference after this many simulated hours (or half the run when shorter)")
      ->check(CLI::Range(0.0, 1e4));
  std::vector<std::string> kinds;
  app.add_option("--kind", kinds, "inject only this fault kind (repeatable; default: every kind)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help, or the option and value CLI11 refused, printed
  }
  if (!kinds.empty()) {
    o.kinds.clear();
    for (const std::string& name : kinds) {
      const auto k = ema::soak::fault_kind(name);
      if (!k) {
        std::cerr << "ema-soak: --kind " << name << ": unknown fault kind; allowed:";
        for (const auto each : ema::soak::kAllFaultKinds) std::cerr << " " << ema::soak::to_string(each);
        std::cerr << "\n";
        return 2;
      }
      o.kinds.push_back(*k);
    }
  }
  static std::atomic<bool> stop{false};
  std::signal(SIGINT, [](int) { stop = true; });
  std::signal(SIGTERM, [](int) { stop = true; });
  o.stop = &stop;
  o.progress = [](const std::string& line) { std::fprintf(stderr, "ema-soak: %s\n", line.c_str()); };
  try {
    const ema::soak::SoakReport r = ema::soak::run_soak(o);
    std::cout << ema::soak::format_report(r, o) << std::flush;
    return r.violation ? 1 : r.interrupted ? 3 : 0;
  } catch (const std::exception& e) {  // a scenario refused by name (ConfigError), a CSV not writable
    std::cerr << "ema-soak: " << e.what() << "\n";
    return 2;
  }
}
