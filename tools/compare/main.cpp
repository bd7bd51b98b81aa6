// ema-compare: runs the estimator and control-law comparison matrix in virtual time and writes its table and CSV.
//
//   ema-compare --config-dir DIR --md FILE --csv FILE [--jobs N]
//   ema-compare --config-dir DIR --trace AXES,RATE_HZ,LATENCY_MS,SIGMA_UM,FLOW,VARIANT FILE
//
// The second form runs one cell (FLOW: eq29|eq30|constant; VARIANT: truth|ekf|ekf-zero|pid) and writes
// its every cycle to FILE (CSV), for investigating a cell.
//
// Prints the headline cell and one verdict line per target; exit status 0 whether or not the targets
// are met (they are benchmarks, reported), 2 on a usage or configuration error.
#include "tools/compare/matrix.hpp"
#include "tools/compare/report.hpp"
#include "firmware/config/config_reader.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <string>
#include <vector>

namespace {

int usage() {
  std::fprintf(stderr,
               "usage: ema-compare --config-dir DIR --md FILE --csv FILE [--jobs N]\n"
               "       ema-compare --config-dir DIR --trace AXES,RATE_HZ,LATENCY_MS,SIGMA_UM,FLOW,VARIANT FILE\n");
  return 2;
}

/// Parses "AXES,RATE_HZ,LATENCY_MS,SIGMA_UM,FLOW,VARIANT"; false when malformed.
bool parse_trace(const std::string& spec, ema::compare::Cell& cell, ema::compare::Variant& variant) {
  using namespace ema;
  char flow[16] = {};
  char var[16] = {};
  double rate = 0.0, lat_ms = 0.0, sigma_um = 0.0;
  int axes = 0;
  if (std::sscanf(spec.c_str(), "%d,%lf,%lf,%lf,%15[^,],%15s", &axes, &rate, &lat_ms, &sigma_um, flow, var) != 6)
    return false;
  cell.axes = axes;
  cell.tracker_rate_hz = rate;
  cell.latency_s = 1e-3 * lat_ms;
  cell.noise_sigma_m = 1e-6 * sigma_um;
  bool flow_ok = false;
  for (control::FlowKind f : {control::FlowKind::kPulsatile, control::FlowKind::kPulsatileHalved,
                              control::FlowKind::kConstant})
    if (std::string(flow) == compare::flow_name(f)) cell.flow = f, flow_ok = true;
  bool var_ok = false;
  for (compare::Variant v : compare::kVariants)
    if (std::string(var) == compare::variant_name(v)) variant = v, var_ok = true;
  return (axes == 1 || axes == 2) && flow_ok && var_ok;
}

struct Options {
  std::string config_dir;
  std::string md_path;
  std::string csv_path;
  std::string trace_spec;
  std::string trace_path;
  int jobs = 2;
};

/// The command line, or nothing when it is malformed (every option takes a value).
std::optional<Options> parse_args(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return std::nullopt;
    if (a == "--config-dir") o.config_dir = argv[++i];
    else if (a == "--trace" && i + 2 < argc) o.trace_spec = argv[++i], o.trace_path = argv[++i];
    else if (a == "--md") o.md_path = argv[++i];
    else if (a == "--csv") o.csv_path = argv[++i];
    else if (a == "--jobs") o.jobs = std::atoi(argv[++i]);
    else return std::nullopt;
  }
  return o;
}

/// The --trace form: one cell, every cycle to o.trace_path.
int run_trace(const Options& o) {
  using namespace ema;
  compare::Cell cell;
  compare::Variant variant = compare::Variant::kEkfFlow;
  if (!parse_trace(o.trace_spec, cell, variant)) return usage();
  try {
    const auto base = firmware::load_scenario(o.config_dir + (cell.axes == 1 ? "/feasible_eq29_1d.toml"
                                                                            : "/feasible_eq29_2d.toml"));
    const compare::Result r = compare::trace_cell(base, cell, variant, o.trace_path);
    std::printf("%s: %s; fault flags 0x%x; wrote %s\n", o.trace_spec.c_str(), compare::figures(r).c_str(),
                r.summary.fault_flags, o.trace_path.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ema-compare: %s\n", e.what());
    return 2;
  }
  return 0;
}

/// The run's summary on stdout: the headline cell of each axis count, the verdicts, the observations.
void print_summary(const std::vector<ema::compare::Result>& results, std::size_t cell_count, std::size_t heart_runs,
                   const std::vector<ema::compare::Verdict>& verdicts, const ema::compare::RunInfo& info,
                   const Options& o) {
  using namespace ema;
  std::size_t seed_runs = 0;
  for (const auto& r : results)
    if (r.consistency.seeds > 1) seed_runs += static_cast<std::size_t>(r.consistency.seeds - 1);
  std::printf("%zu runs (%zu cells x %d variants), %zu more tracker seeds of (b) for its consistency and %zu "
              "heart-rate runs (%zu cells x %d variants) in %.1f s on %d worker threads (%s)\n",
              results.size(), cell_count, compare::kVariantCount, seed_runs, heart_runs,
              heart_runs / compare::kHeartVariantCount, compare::kHeartVariantCount, info.wall_s, o.jobs,
              info.machine.c_str());
  for (int axes : {1, 2}) {
    std::printf("headline %dD (100 Hz, 10 ms, 10 um, eq. 29, v0 = 3 mm/s):\n", axes);
    for (compare::Variant v : compare::kVariants)
      if (const compare::Result* r = compare::find(results, compare::headline_cell(axes), v))
        std::printf("  %-9s %s\n", compare::variant_name(v), compare::figures(*r).c_str());
  }
  for (const auto& v : verdicts) std::printf("%s\n", v.line.c_str());
  std::printf("%s\n", compare::observations(results).c_str());
  std::printf("%s\n", compare::consistency_observation(results).c_str());
  std::printf("wrote %s and %s\n", o.md_path.c_str(), o.csv_path.c_str());
}

/// The matrix form: every cell and variant, the CSV and the Markdown report.
int run_comparison(const Options& o) {
  using namespace ema;
  try {
    const firmware::Scenario base1d = firmware::load_scenario(o.config_dir + "/feasible_eq29_1d.toml");
    const firmware::Scenario base2d = firmware::load_scenario(o.config_dir + "/feasible_eq29_2d.toml");
    const std::vector<compare::Cell> cells = compare::matrix_cells();

    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<compare::Result> results = compare::run_matrix(base1d, base2d, cells, o.jobs);
    const std::vector<compare::HeartResult> heart = compare::run_heart_matrix(base1d, compare::heart_cells(), o.jobs);
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    const std::vector<compare::Verdict> verdicts = {compare::headline_verdict(results, 1),
                                                    compare::headline_verdict(results, 2),
                                                    compare::flow_estimation_verdict(results),
                                                    compare::heart_rate_verdict(heart)};
    compare::RunInfo info;
    info.machine = compare::machine_description();
    info.workers = o.jobs;
    info.wall_s = wall_s;
    info.command = "scripts/compare.sh";
    compare::write_csv(o.csv_path, results);
    compare::write_markdown(o.md_path, results, heart, verdicts, base1d, info);
    print_summary(results, cells.size(), heart.size(), verdicts, info, o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ema-compare: %s\n", e.what());
    return 2;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::optional<Options> o = parse_args(argc, argv);
  if (!o || o->config_dir.empty()) return usage();
  if (!o->trace_spec.empty()) return run_trace(*o);
  if (o->md_path.empty() || o->csv_path.empty() || o->jobs < 1) return usage();
  return run_comparison(*o);
}
