// ema-drag-study: what the drag's vector form (control/plant.hpp) changes against the former per-axis
// form, on one scenario. Runs it closed loop with the plant and the law each under either model (the
// truth estimator, so that only the drag model differs between the runs; then the scenario's own
// estimator), and prints Markdown: the drag difference along the run and each run's tracking.
//
//   ema-drag-study [SCENARIO.toml]     (default config/feasible_diagonal_2d.toml)
#include "control/plant.hpp"
#include "firmware/sim/scenario.hpp"
#include "firmware/sim/sim_session.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

namespace {

using ema::control::AxisVector;
using ema::control::DragModel;

const char* model_name(DragModel m) { return m == DragModel::kVector ? "vector" : "per-axis"; }

/// One closed-loop run: the true positions of every cycle, the summary, and the drag difference seen.
struct Run {
  std::vector<AxisVector> position_m;
  std::vector<AxisVector> reference_m;
  ema::firmware::RunSummary summary;
  double max_drag_diff_mps2 = 0.0;   ///< [m/s^2] largest |D_vector(w) - D_per-axis(w)| at the true w
  double sum_sq_drag_diff = 0.0;     ///< [m^2/s^4]
  double max_rel_drag_diff = 0.0;    ///< [1] largest |difference| / |D_vector(w)| where |w| > 1 um/s
  double max_drag_mps2 = 0.0;        ///< [m/s^2] largest |D_vector(w)|
};

Run run(ema::firmware::Scenario cfg, DragModel plant, DragModel law) {
  cfg.sim.drag = plant;
  cfg.law.drag = law;
  Run r;
  r.summary = ema::firmware::run_simulation(cfg, [&](const ema::firmware::LogRow& s) {
    r.position_m.push_back(s.truth->position_m);
    r.reference_m.push_back(s.record.yd_m);
    const AxisVector w = s.truth->velocity_mps - s.truth->flow_mps;
    const AxisVector vec = ema::control::drag_accel(cfg.plant, w, cfg.axes);
    const double diff = (vec - ema::control::drag_accel(cfg.plant, w, cfg.axes, DragModel::kPerAxis)).norm();
    r.max_drag_diff_mps2 = std::max(r.max_drag_diff_mps2, diff);
    r.sum_sq_drag_diff += diff * diff;
    r.max_drag_mps2 = std::max(r.max_drag_mps2, vec.norm());
    if (w.norm() > 1e-6) r.max_rel_drag_diff = std::max(r.max_rel_drag_diff, diff / vec.norm());
  });
  return r;
}

/// [m] RMS over the cycles of |p_a - p_b|: how far apart two runs' robots are.
double rms_apart_m(const Run& a, const Run& b) {
  const std::size_t n = std::min(a.position_m.size(), b.position_m.size());
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) sum += (a.position_m[i] - b.position_m[i]).squaredNorm();
  return n ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
}

void study(const ema::firmware::Scenario& cfg, const char* estimator) {
  const Run reference = run(cfg, DragModel::kVector, DragModel::kVector);
  std::printf("\n### %s\n\n", estimator);
  std::printf("| plant | law | RMS error | max error | max \\|u\\| | verdict | RMS distance to vector/vector |\n");
  std::printf("| --- | --- | ---: | ---: | ---: | --- | ---: |\n");
  for (const DragModel plant : {DragModel::kVector, DragModel::kPerAxis})
    for (const DragModel law : {DragModel::kVector, DragModel::kPerAxis}) {
      const Run r = plant == DragModel::kVector && law == DragModel::kVector ? reference : run(cfg, plant, law);
      std::printf("| %s | %s | %.3g um | %.3g um | %.3g T/m | %s | %.3g um |\n", model_name(plant), model_name(law),
                  1e6 * r.summary.rms_error_m, 1e6 * r.summary.max_error_m, r.summary.max_u_tpm,
                  ema::firmware::to_string(r.summary.verdict), 1e6 * rms_apart_m(r, reference));
    }
  const double cycles = static_cast<double>(std::max<std::size_t>(reference.position_m.size(), 1));
  std::printf("\nDrag along the vector/vector run, at the true relative velocity of each cycle: largest |D| %.4g m/s^2; "
              "|D_vector - D_per-axis| largest %.4g m/s^2, RMS %.4g m/s^2, largest share of |D| %.3g %%.\n",
              reference.max_drag_mps2, reference.max_drag_diff_mps2, std::sqrt(reference.sum_sq_drag_diff / cycles),
              100.0 * reference.max_rel_drag_diff);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : "config/feasible_diagonal_2d.toml";
  try {
    const ema::firmware::Scenario cfg = ema::firmware::load_scenario(path);
    if (cfg.axes < 2) std::printf("note: %s has one axis, where the two models are the same\n", path.c_str());
    std::printf("## Vector against per-axis drag: %s (%d axes, %.0f s)\n", path.c_str(), cfg.axes, cfg.sim.duration_s);
    ema::firmware::Scenario truth = cfg;
    truth.estimator = ema::firmware::EstimatorKind::kTruth;
    truth.flow_knowledge = ema::firmware::FlowKnowledge::kKnown;
    study(truth, "Truth estimator, flow known (only the drag model differs)");
    if (cfg.estimator != ema::firmware::EstimatorKind::kTruth) study(cfg, "The scenario's own estimator");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ema-drag-study: %s\n", e.what());
    return 1;
  }
  return 0;
}
