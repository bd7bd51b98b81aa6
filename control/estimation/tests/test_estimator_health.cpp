// Measurement guards, latency handling and health reporting.
#include "control/estimation/ekf_state_estimator.hpp"
#include "plant_sim.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

namespace ema::control::estimation {
namespace {

constexpr std::int64_t kMs = 1'000'000;

// A filter run for `cycles` on the reference case (100 Hz, 10 ms latency, 10 um, eq. 29 v0 3 mm/s).
struct Running {
  testing::SimSettings s;
  testing::PlantSim sim;
  std::unique_ptr<EkfStateEstimator> est;
  AxisVector u = AxisVector::Zero();

  explicit Running(const EstimatorConfig& cfg = EstimatorConfig{}, int cycles = 500)
      : s(), sim(s, 11u), est(std::make_unique<EkfStateEstimator>(cfg)) {
    est->reset(sim.capture());
    for (int k = 0; k < cycles; ++k) cycle();
  }
  std::optional<MeasurementResult> cycle() {
    auto r = testing::run_cycle(sim, *est, u);
    u = testing::test_gradient(to_seconds(sim.now_ns()));
    return r;
  }
  PositionMeasurement frame_at(std::int64_t t_ns) const {
    PositionMeasurement m;
    m.timestamp_ns = t_ns;
    m.position_m = est->estimate().position_m;  // a plausible position: no outlier
    m.sequence = 999999;
    return m;
  }
};

// The tracker stops after the frame stamped 1.00 s. That frame arrives (10 ms latency) and is
// accepted at 1.01 s; the limit is 3 periods = 30 ms, so the estimator must be starved from the first
// cycle past 1.04 s, i.e. 1.041 s at 1 kHz: within 3 periods of 1.02 s, when the first missing frame
// was due. It must not report starvation while frames flow (their gap is one period, 10 ms).
TEST(EstimatorHealth, TrackerThatStopsIsReportedStarvedWithinThreePeriods) {
  Running r(EstimatorConfig{}, 1000);  // now = 1.000 s, frame 1.00 s captured
  EXPECT_FALSE(r.est->health().starved);
  r.sim.set_tracking(false);
  while (r.sim.now_ns() < 1040 * kMs) {
    r.cycle();
    ASSERT_FALSE(r.est->health().starved) << "at t = " << to_seconds(r.sim.now_ns());
  }
  r.cycle();  // 1.041 s
  const EstimatorHealth h = r.est->health();
  EXPECT_TRUE(h.starved);
  // The newest accepted frame was taken at 1.00 s: its age is 41 ms.
  EXPECT_NEAR(h.time_since_measurement_s, 0.041, 1e-9);
}

// History of 64 slots at 1 kHz: the oldest stored cycle starts 63 ms before now. A frame stamped 70 ms
// ago must be rejected and counted, and leave the estimate exactly as it was; one stamped 60 ms ago is
// still inside and is applied.
TEST(EstimatorHealth, FrameOlderThanHistoryIsRejectedCountedAndNotApplied) {
  Running r(EstimatorConfig{}, 440);
  PositionMeasurement inside = r.frame_at(r.sim.now_ns());
  for (int a = 0; a < kMaxAxes; ++a) {
    inside.position_m(a) = r.sim.truth()[static_cast<std::size_t>(a)].s.position_m;
  }
  for (int k = 0; k < 60; ++k) r.cycle();
  const std::int64_t now = r.sim.now_ns();
  const StateEstimate before = r.est->estimate();
  const std::uint32_t accepted_before = r.est->health().accepted;

  PositionMeasurement old = r.frame_at(now - 70 * kMs);
  old.position_m.array() += 30e-6;  // would move the estimate if applied
  EXPECT_EQ(r.est->add_measurement(old), MeasurementResult::kRejectedTooOld);
  const EstimatorHealth h = r.est->health();
  EXPECT_EQ(h.rejected_too_old, 1u);
  EXPECT_EQ(h.accepted, accepted_before);
  EXPECT_EQ(r.est->estimate().position_m, before.position_m);
  EXPECT_EQ(r.est->estimate().velocity_mps, before.velocity_mps);
  EXPECT_EQ(r.est->estimate().flow_mps, before.flow_mps);

  ASSERT_EQ(inside.timestamp_ns, now - 60 * kMs);
  EXPECT_EQ(r.est->add_measurement(inside), MeasurementResult::kAccepted);
}

TEST(EstimatorHealth, NonFiniteFutureAndOutlierFramesAreRejectedAndCounted) {
  Running r;
  const std::int64_t now = r.sim.now_ns();
  PositionMeasurement nan_frame = r.frame_at(now - 5 * kMs);
  nan_frame.position_m(1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(r.est->add_measurement(nan_frame), MeasurementResult::kRejectedNonFinite);
  EXPECT_EQ(r.est->add_measurement(r.frame_at(now + 1 * kMs)),
            MeasurementResult::kRejectedFromFuture);
  // 1 mm off on one axis: with S ~ (10 um)^2 + P_pp its NIS is ~1e4, far past the 3-axis gate 16.3.
  PositionMeasurement far = r.frame_at(now - 5 * kMs);
  far.position_m(0) += 1e-3;
  EXPECT_EQ(r.est->add_measurement(far), MeasurementResult::kRejectedOutlier);
  const EstimatorHealth h = r.est->health();
  EXPECT_EQ(h.rejected_other, 3u);
  EXPECT_EQ(h.rejected_too_old, 0u);
  EXPECT_FALSE(h.diverged);  // one outlier is not a lost track
}

TEST(EstimatorHealth, ConsecutiveOutliersReportDivergence) {
  Running r;
  for (int k = 0; k < EstimatorConfig{}.max_consecutive_outliers; ++k) {
    PositionMeasurement far = r.frame_at(r.sim.now_ns());
    far.position_m(0) += 1e-3;
    EXPECT_EQ(r.est->add_measurement(far), MeasurementResult::kRejectedOutlier);
  }
  EXPECT_TRUE(r.est->health().diverged);
}

// A frame applied 10 ms late through the rollback must leave the same state as the same frame applied
// on time: both filters integrate the same inputs over the same instants and update at the same
// instant, so they agree to rounding (1e-12 relative).
TEST(EstimatorHealth, LateFrameGivesTheSameStateAsOnTime) {
  EstimatorConfig cfg;
  testing::SimSettings s;
  s.axes = 3;
  s.latency_ns = 0;
  testing::PlantSim sim(s, 5u);
  EkfStateEstimator on_time(cfg);
  EkfStateEstimator late(cfg);
  const PositionMeasurement first = sim.capture();
  on_time.reset(first);
  late.reset(first);
  std::optional<PositionMeasurement> pending;
  std::int64_t pending_arrival = 0;
  AxisVector u = testing::test_gradient(0.0);
  for (int k = 1; k <= 300; ++k) {
    sim.step(u);
    on_time.propagate(sim.now_ns(), u);
    late.propagate(sim.now_ns(), u);
    if (auto m = sim.arrived()) {
      on_time.add_measurement(*m);
      pending = *m;
      pending_arrival = sim.now_ns() + 10 * kMs;
    }
    if (pending && sim.now_ns() == pending_arrival) {
      EXPECT_EQ(late.add_measurement(*pending), MeasurementResult::kAccepted);
      pending.reset();
      for (int a = 0; a < s.axes; ++a) {
        EXPECT_TRUE(late.axis_state(a).isApprox(on_time.axis_state(a), 1e-12));
        EXPECT_TRUE(late.axis_covariance(a).isApprox(on_time.axis_covariance(a), 1e-12));
      }
    }
    u = testing::test_gradient(to_seconds(sim.now_ns()));
  }
}

TEST(EstimatorHealth, ZeroFlowModeKeepsFlowAtZero) {
  EstimatorConfig cfg;
  cfg.flow_model = FlowModel::kZero;
  cfg.gate_nis = 1e3;
  Running r(cfg, 500);
  EXPECT_EQ(r.est->estimate().flow_mps, AxisVector::Zero());
  EXPECT_EQ(r.est->health().flow_sigma_mps, AxisVector::Zero());
}

TEST(EstimatorHealth, EstimateIsInvalidBeforeTheFirstMeasurement) {
  EkfStateEstimator est{EstimatorConfig{}};
  est.propagate(1 * kMs, AxisVector::Zero());
  EXPECT_FALSE(est.estimate().valid);
  EXPECT_TRUE(est.health().starved);
}

}  // namespace
}  // namespace ema::control::estimation
