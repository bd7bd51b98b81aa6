// The estimator and control-law comparison matrix: scenario cells, the four estimator/law variants run on each, and
// the verdicts on the targets. Pure wiring of firmware::run_simulation(); no I/O here.
#pragma once

#include "control/flow.hpp"
#include "firmware/sim/scenario.hpp"
#include "firmware/run_summary.hpp"

#include <string>
#include <utility>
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

/// The comparison's targets as verdicts, each with its figures.
struct Verdict {
  bool pass = false;
  std::string line;  ///< "PASS|FAIL <target>: <figures>"
};

/// Statistical consistency of a Kalman variant's filter over its runs (every seed of the cell), from
/// kSettleS on: the acquisition from the reset prior is a transient, not the filter's steady statistics.
struct Consistency {
  int seeds = 0;             ///< runs summed
  int dof = 0;               ///< [1] degrees of freedom of one sample (the axes)
  long nis_frames = 0;       ///< accepted frames
  double nis_sum = 0.0;      ///< sum of their NIS
  long nees_samples = 0;     ///< position samples, one per axis set every kNeesSpacingS
  double nees_sum = 0.0;     ///< sum of their position NEES, (y^ - y)' P_pos^-1 (y^ - y) over the axes

  double nis_mean() const { return nis_frames > 0 ? nis_sum / static_cast<double>(nis_frames) : 0.0; }
  double nees_mean() const { return nees_samples > 0 ? nees_sum / static_cast<double>(nees_samples) : 0.0; }
  /// The two-sided 95 % band of the mean of n independent chi-square(dof) samples: chi-square(n dof)'s
  /// 2.5 % and 97.5 % points over n (Wilson-Hilferty). {0, 0} for n = 0.
  static std::pair<double, double> band(long n, int dof);
  /// Adds another run's sums.
  void merge(const Consistency& o);
};

/// [s] Consistency is summed from here on (the acquisition from the reset prior is over, matrix.cpp).
inline constexpr double kSettleS = 2.0;
/// [s] Spacing of the NEES samples: the position error decorrelates within it (matrix.cpp).
inline constexpr double kNeesSpacingS = 1.0;
/// Noise seeds of the tracker run for variant (b)'s consistency (the first is the table's run).
inline constexpr int kConsistencySeeds = 3;

/// One run's figures.
struct Result {
  Cell cell;
  Variant variant = Variant::kTruth;
  firmware::RunSummary summary;
  double closed_loop_s = 0.0;     ///< [s] time in closed loop
  double time_at_cap_s = 0.0;     ///< [s] time the cap or a current limit reduced the request
  bool faulted = false;           ///< the loop latched a fault (estimator starved/diverged, ...)
  Consistency consistency;        ///< the filter's, for the Kalman variants; (b) over kConsistencySeeds runs
};

/// Runs one cell/variant in virtual time (variant (b) once per consistency seed; the figures are the
/// first seed's, the one every variant shares).
Result run_cell(const firmware::Scenario& base, const Cell& cell, Variant v);

/// The second table: the heart beating at a rate the estimator does not know, on the headline tracker
/// (1 axis, 100 Hz, 10 ms, 10 um) at v0 = 3 mm/s, with a waveform of the fundamental and two harmonics.
struct HeartCell {
  double start_hz = 1.0;  ///< [Hz] heart rate at t = 0
  double end_hz = 1.0;    ///< [Hz] at the end of the 20 s run (linear drift)
};

/// What runs on a heart cell.
enum class HeartVariant {
  kTracked,  ///< GLC, EKF tracking the rate from the prior 1.0 Hz (the shipped estimator)
  kKnown,    ///< GLC, the same EKF handed the true rate every cycle (the reference)
  kPid,      ///< PID baseline, EKF tracking the rate for its velocity
};
inline constexpr HeartVariant kHeartVariants[] = {HeartVariant::kTracked, HeartVariant::kKnown, HeartVariant::kPid};
inline constexpr int kHeartVariantCount = 3;
const char* heart_variant_name(HeartVariant v);
const char* heart_variant_description(HeartVariant v);

/// 0.8, 1.0, 1.4 and 2.0 Hz constant, and four drifts by 20 % over the run, up and down.
std::vector<HeartCell> heart_cells();

struct HeartResult {
  HeartCell cell;
  HeartVariant variant = HeartVariant::kTracked;
  firmware::RunSummary summary;
  bool faulted = false;
};

/// The result of (cell, variant) in results, or nullptr.
const HeartResult* find(const std::vector<HeartResult>& results, const HeartCell& cell, HeartVariant v);

/// base1d (feasible_eq29_1d.toml) set up for the heart cell and variant. Throws like configure().
firmware::Scenario configure_heart(const firmware::Scenario& base1d, const HeartCell& cell, HeartVariant v);
/// Every heart cell and variant on `workers` threads, cell-major.
std::vector<HeartResult> run_heart_matrix(const firmware::Scenario& base1d, const std::vector<HeartCell>& cells,
                                          int workers);
/// The heart-rate target: in every cell the tracked rate's RMS within 1.5 times the known rate's, no
/// fault, the verdict tracked.
Verdict heart_rate_verdict(const std::vector<HeartResult>& results);
/// The cells where variant (b)'s mean NIS and mean NEES lie in their 95 % bands.
std::string consistency_observation(const std::vector<Result>& results);

/// Runs one cell/variant and writes every cycle (time, true and estimated state, flow, gradient, fault
/// flags) of axis 0 as CSV to path, for investigating a cell. Throws std::runtime_error naming the path.
Result trace_cell(const firmware::Scenario& base, const Cell& cell, Variant v, const std::string& path);

/// Runs every (cell, variant) of the list on `workers` threads; results in the order cell-major,
/// variant-minor (index = cell * kVariantCount + variant). base1d/base2d are read-only while running.
std::vector<Result> run_matrix(const firmware::Scenario& base1d, const firmware::Scenario& base2d,
                               const std::vector<Cell>& cells, int workers);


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
