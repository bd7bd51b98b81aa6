// The comparison matrix of issue 5: scenario cells, the four estimator/law variants run on each, and
// the verdicts on the targets. Pure wiring of firmware::run_simulation(); no I/O here.
#pragma once

#include "control/flow.hpp"
#include "firmware/sim/scenario.hpp"
#include "firmware/run_summary.hpp"

#include <string>
#include <vector>

namespace ema::compare {

/// One scenario: what the tracker delivers, the flow, and the number of axes.
struct Cell {
  int axes = 1;                      ///< 1 (feasible_eq29_1d.toml) or 2 (feasible_eq29_2d.toml)
  double tracker_rate_hz = 100.0;    ///< [Hz]
  double latency_s = 0.010;          ///< [s]
  double noise_sigma_m = 10e-6;      ///< [m] per axis
  control::FlowKind flow = control::FlowKind::kPulsatile;  ///< eq. 29, eq. 30 or constant
  double flow_mean_mps = 0.003;      ///< [m/s] v0
};

/// What runs on a cell.
enum class Variant {
  kTruth,         ///< (a) GLC, truth estimator, flow known: the law alone, sensing aside
  kEkfFlow,       ///< (b) GLC, EKF estimating the flow (periodic model)
  kEkfZeroFlow,   ///< (c) GLC, EKF with the flow assumed zero
  kPid,           ///< (d) PID baseline (no linearization), EKF with flow estimation for its velocity
};
inline constexpr Variant kVariants[] = {Variant::kTruth, Variant::kEkfFlow, Variant::kEkfZeroFlow, Variant::kPid};
inline constexpr int kVariantCount = 4;

/// Short column name: "truth", "ekf", "ekf-zero", "pid".
const char* variant_name(Variant v);
/// One-line description for the table's legend.
const char* variant_description(Variant v);
/// "eq29", "eq30", "constant".
const char* flow_name(control::FlowKind f);

/// The 2 x 3 x 2 x 3 x 2 = 72 cells: tracker {30, 100} Hz, latency {0, 10, 30} ms, sigma {10, 50} um,
/// flow {eq. 29, eq. 30, constant} at v0 = 3 mm/s, 1 and 2 axes.
std::vector<Cell> matrix_cells();

/// The cell the first target names: 100 Hz, 10 ms, 10 um, eq. 29, on `axes` axes.
Cell headline_cell(int axes);

/// base (feasible_eq29_1d.toml or _2d.toml, loaded) set up for cell and variant: the simulated tracker,
/// the flow, the EKF's tracker figures (rate, noise, latency: a bench configures its tracker), the
/// estimator kind and flow knowledge, and the law. Throws std::runtime_error when the estimator
/// configuration that results is invalid (names the field).
firmware::Scenario configure(const firmware::Scenario& base, const Cell& cell, Variant v);

/// One run's figures.
struct Result {
  Cell cell;
  Variant variant = Variant::kTruth;
  firmware::RunSummary summary;
  double closed_loop_s = 0.0;     ///< [s] time in closed loop
  double time_at_cap_s = 0.0;     ///< [s] time the cap or a current limit reduced the request
  bool faulted = false;           ///< the loop latched a fault (estimator starved/diverged, ...)
};

/// Runs one cell/variant in virtual time.
Result run_cell(const firmware::Scenario& base, const Cell& cell, Variant v);

/// Runs one cell/variant and writes every cycle (time, true and estimated state, flow, gradient, fault
/// flags) of axis 0 as CSV to path, for investigating a cell. Throws std::runtime_error naming the path.
Result trace_cell(const firmware::Scenario& base, const Cell& cell, Variant v, const std::string& path);

/// Runs every (cell, variant) of the list on `workers` threads; results in the order cell-major,
/// variant-minor (index = cell * kVariantCount + variant). base1d/base2d are read-only while running.
std::vector<Result> run_matrix(const firmware::Scenario& base1d, const firmware::Scenario& base2d,
                               const std::vector<Cell>& cells, int workers);

/// The targets of issue 5 as verdicts, each with its figures.
struct Verdict {
  bool pass = false;
  std::string line;  ///< "PASS|FAIL <target>: <figures>"
};

/// Target 1 on the headline cell of `axes` axes: GLC + EKF RMS <= 25 um and PID RMS >= 3x that.
/// results must hold the headline cell's four variants.
Verdict headline_verdict(const std::vector<Result>& results, int axes);
/// Target 2: in every cell, RMS with flow estimation <= RMS with the flow assumed zero (and no fault
/// with flow estimation); the line names every cell that misses.
Verdict flow_estimation_verdict(const std::vector<Result>& results);

/// Not a target, but what a reader of the table should not miss: in how many cells GLC + EKF is within
/// 25 um RMS, and in how many the PID baseline beats it.
std::string observations(const std::vector<Result>& results);

/// The result of (cell, variant) in results, or nullptr.
const Result* find(const std::vector<Result>& results, const Cell& cell, Variant v);

}  // namespace ema::compare
