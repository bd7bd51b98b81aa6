// The vector drag in closed loop: with one axis the run is the same, cycle for cycle, as with the former
// per-axis drag in the plant and the law (which the scalar functions of control/plant.hpp compute).
#include "closed_loop/sim_fixture.hpp"

#include <gtest/gtest.h>

namespace ema::testing {
namespace {

void expect_same_vectors(const control::AxisVector& a, const control::AxisVector& b, std::size_t cycle,
                         const char* what) {
  for (int k = 0; k < control::kMaxAxes; ++k) ASSERT_EQ(a[k], b[k]) << what << " at cycle " << cycle << " axis " << k;
}

TEST(VectorDragLoop, OneAxisRunIsTheSameAsWithThePerAxisDragBitForBit) {
  // The shipped 1-axis scenario as it runs (EKF, noisy tracker, eq. 29): every logged figure of every
  // cycle, and the summary, the same double under both models. The per-axis path is the former code's
  // arithmetic: the scalar drag_accel on each axis, in the plant and in the law.
  const firmware::Scenario vector_cfg = shipped("feasible_eq29_1d.toml");
  firmware::Scenario per_axis_cfg = vector_cfg;
  per_axis_cfg.sim.drag = control::DragModel::kPerAxis;
  per_axis_cfg.law.drag = control::DragModel::kPerAxis;
  const SimRun a = run(vector_cfg);
  const SimRun b = run(per_axis_cfg);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    const firmware::LogRow &x = a.samples[i], &y = b.samples[i];
    expect_same_vectors(x.truth->position_m, y.truth->position_m, i, "true position");
    expect_same_vectors(x.truth->velocity_mps, y.truth->velocity_mps, i, "true velocity");
    expect_same_vectors(x.record.y_m, y.record.y_m, i, "estimated position");
    expect_same_vectors(x.record.vhat_mps, y.record.vhat_mps, i, "estimated velocity");
    expect_same_vectors(x.record.uraw_tpm, y.record.uraw_tpm, i, "request");
    expect_same_vectors(x.record.u_tpm, y.record.u_tpm, i, "applied gradient");
    ASSERT_EQ(x.record.authority_ok, y.record.authority_ok) << i;
  }
  EXPECT_EQ(a.summary.rms_error_m, b.summary.rms_error_m);
  EXPECT_EQ(a.summary.max_error_m, b.summary.max_error_m);
  EXPECT_EQ(a.summary.verdict, b.summary.verdict);
}

TEST(VectorDragLoop, DiagonalMotionDiffersBetweenTheModels) {
  // The same comparison in 2 axes on the diagonal scenario must differ: the test above would pass as well
  // if the model switch reached nothing. 3 s: the diagonal leg starts at 1 s.
  firmware::Scenario vector_cfg = shipped("feasible_diagonal_2d.toml");
  vector_cfg.sim.duration_s = 3.0;
  firmware::Scenario per_axis_cfg = vector_cfg;
  per_axis_cfg.sim.drag = control::DragModel::kPerAxis;
  const SimRun a = run(vector_cfg);
  const SimRun b = run(per_axis_cfg);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  double largest = 0.0;
  for (std::size_t i = 0; i < a.samples.size(); ++i)
    largest = std::max(largest, (a.samples[i].truth->position_m - b.samples[i].truth->position_m).norm());
  EXPECT_GT(largest, 0.0);
}

}  // namespace
}  // namespace ema::testing
