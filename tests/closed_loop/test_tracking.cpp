// Tracking on the feasible scenario (eq. 29 flow, v0 = 3 mm/s) with the truth estimator.
#include "closed_loop/sim_fixture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace ema::testing {
namespace {

firmware::Scenario truth(firmware::FlowKnowledge flow) {
  firmware::Scenario cfg = shipped("feasible_eq29_1d.toml");
  cfg.estimator = firmware::EstimatorKind::kTruth;
  cfg.flow_knowledge = flow;
  return cfg;
}

TEST(Tracking, FlowKnownTracksWithinTenMicrometres) {
  const SimRun r = run(truth(firmware::FlowKnowledge::kKnown));
  RecordProperty("rms_error_m", std::to_string(r.summary.rms_error_m));
  EXPECT_EQ(r.summary.verdict, firmware::Verdict::kTracked) << r.summary.reason;
  EXPECT_LT(r.summary.rms_error_m, 10e-6);
}

TEST(Tracking, FlowUnknownIsRejectedByThePiWithoutDrift) {
  const SimRun r = run(truth(firmware::FlowKnowledge::kZero));
  RecordProperty("rms_error_m", std::to_string(r.summary.rms_error_m));
  EXPECT_LT(r.summary.rms_error_m, 1e-3);
  // No drift: the mean error over the last 2 s (two cardiac periods) is near zero. The unmodelled flow
  // is a 1 Hz disturbance with zero-mean pulse around the mean 3 mm/s, which the integral removes.
  double sum = 0.0;
  int n = 0;
  for (const auto& s : r.samples)
    if (s.record.t_ns >= 18'000'000'000LL) {
      sum += s.record.yd_m[0] - s.truth->position_m[0];
      ++n;
    }
  const double mean = sum / n;
  RecordProperty("late_mean_error_m", std::to_string(mean));
  EXPECT_LT(std::abs(mean), 0.1 * r.summary.rms_error_m + 1e-6);
}

TEST(Tracking, KnownFlowTracksBetterThanUnknownFlow) {
  // The flow is the largest disturbance: knowing it must help (a sanity check on the law's use of v_f^).
  const SimRun known = run(truth(firmware::FlowKnowledge::kKnown));
  const SimRun unknown = run(truth(firmware::FlowKnowledge::kZero));
  EXPECT_LT(known.summary.rms_error_m, unknown.summary.rms_error_m);
}

}  // namespace
}  // namespace ema::testing
