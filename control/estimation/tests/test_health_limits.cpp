// The estimator's health limits derived from the declared tracker (health_limits.hpp).
#include "control/estimation/health_limits.hpp"

#include "control/estimation/ekf_state_estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ema::control::estimation {
namespace {

EstimatorConfig one_axis(double rate_hz, double latency_s) {
  EstimatorConfig c;
  c.axes = 1;
  c.measurement_rate_hz = rate_hz;
  c.max_latency_s = latency_s;
  return c;
}

TEST(HealthLimits, HistoryCoversTheLatencyAndTwoFramePeriods) {
  // 100 Hz, 30 ms, 1 kHz loop: ceil((0.030 + 2 x 0.010) x 1000) + 4 = 50 + 4 = 54 cycles.
  EXPECT_EQ(derive_health_limits(one_axis(100.0, 0.030)).history_capacity, 54);
  // 20 Hz, 100 ms: ceil(200) + 4 = 204 is beyond the 128 cycles the filter holds: capped.
  EXPECT_EQ(derive_health_limits(one_axis(20.0, 0.100)).history_capacity, kMaxHistory);
}

TEST(HealthLimits, StarvationIsThreeFramePeriodsBeyondTheLatency) {
  // 3 / 30 Hz + 30 ms = 0.1 + 0.03 = 0.13 s; 3 / 100 Hz + 0 = 0.03 s.
  EXPECT_NEAR(derive_health_limits(one_axis(30.0, 0.030)).starvation_s, 0.13, 1e-12);
  EXPECT_NEAR(derive_health_limits(one_axis(100.0, 0.0)).starvation_s, 0.03, 1e-12);
}

TEST(HealthLimits, PriorSpreadMatchesTheClosedFormOfAStillFluidModel) {
  // With no flow states and no process noise the filter's axis is p' = v, v' = a1 v (linearized at rest:
  // the quadratic drag terms have zero slope at v = 0). From the prior (sigma_m on p, sigma_v on v):
  //   sigma_p(t)^2 = sigma_m^2 + sigma_v^2 ((1 - exp(a1 t)) / -a1)^2.
  EstimatorConfig c = one_axis(100.0, 0.030);
  c.flow_model = FlowModel::kZero;
  c.accel_noise_psd = 0.0;
  const double t = 0.040, a1 = c.plant.a1;
  const double reach = (1.0 - std::exp(a1 * t)) / -a1;
  const double expected = std::sqrt(c.measurement_sigma_m * c.measurement_sigma_m +
                                    c.velocity_prior_sigma_mps * c.velocity_prior_sigma_mps * reach * reach);
  EXPECT_NEAR(prior_position_sigma_m(c, t), expected, 0.01 * expected);
}

TEST(HealthLimits, DivergenceLimitIsTwiceThePriorSpreadUntilTheSecondFrameWhenThatExceedsOneMillimetre) {
  // 30 Hz, 30 ms, periodic flow: the second frame comes 1/30 + 0.03 = 63 ms after the first.
  const EstimatorConfig slow = one_axis(30.0, 0.030);
  const double spread = prior_position_sigma_m(slow, 1.0 / 30.0 + 0.030);
  ASSERT_GT(2.0 * spread, kDefaultMaxPositionSigmaM);  // the case the rule is for
  EXPECT_DOUBLE_EQ(derive_health_limits(slow).max_position_sigma_m, 2.0 * spread);
  // A fast tracker's prior never gets near 1 mm: the default stands.
  const EstimatorConfig fast = one_axis(200.0, 0.0);
  ASSERT_LT(2.0 * prior_position_sigma_m(fast, 1.0 / 200.0), kDefaultMaxPositionSigmaM);
  EXPECT_DOUBLE_EQ(derive_health_limits(fast).max_position_sigma_m, kDefaultMaxPositionSigmaM);
}

TEST(HealthLimits, DerivedLimitsLetAFilterRideOutItsFirstFramesFromATrackerAsDeclared) {
  // The case the fixed 50 ms / 1 mm limits failed: 30 Hz, 30 ms latency. Frames captured every 1/30 s
  // arrive 30 ms late, at rest at the origin; with the derived limits the filter is neither starved nor
  // diverged at any cycle of the first second.
  EstimatorConfig c = one_axis(30.0, 0.030);
  const HealthLimits h = derive_health_limits(c);
  c.history_capacity = h.history_capacity;
  c.starvation_periods = h.starvation_s * c.measurement_rate_hz;
  c.max_position_sigma_m = h.max_position_sigma_m;
  ASSERT_FALSE(c.validate().has_value());
  EkfStateEstimator ekf(c);
  constexpr std::int64_t kCycleNs = 1'000'000, kFrameNs = 33'333'333, kLatencyNs = 30'000'000;
  std::int64_t next_capture_ns = 0;
  bool started = false;
  for (std::int64_t now = 0; now <= 1'000'000'000; now += kCycleNs) {
    if (started) ekf.propagate(now, AxisVector::Zero());
    if (now >= next_capture_ns + kLatencyNs) {
      PositionMeasurement m;
      m.timestamp_ns = next_capture_ns;
      m.sequence = static_cast<std::uint32_t>(next_capture_ns / kFrameNs);
      if (!started) {
        ekf.reset(m);
        ekf.propagate(now, AxisVector::Zero());
        started = true;
      } else {
        ekf.add_measurement(m);
      }
      next_capture_ns += kFrameNs;
    }
    if (!started) continue;
    const EstimatorHealth hl = ekf.health();
    ASSERT_FALSE(hl.starved) << "at " << now / kCycleNs << " ms";
    ASSERT_FALSE(hl.diverged) << "at " << now / kCycleNs << " ms";
  }
}

TEST(OutlierProbability, ComesFromTheChiSquareTailAtTheScaledGate) {
  EstimatorConfig c = one_axis(100.0, 0.0);
  // A tracker as noisy as declared: the 99.9 % gate passes 99.9 % of frames.
  EXPECT_NEAR(outlier_probability(c, c.measurement_sigma_m), 1e-3, 1e-5);
  // Twice as noisy: the NIS is 4 chi2(1), beyond 10.828 when chi2(1) > 2.707, the 90 % point (tables).
  EXPECT_NEAR(outlier_probability(c, 2.0 * c.measurement_sigma_m), 0.100, 1e-3);
  // Two axes, twice as noisy: chi2(2) > 13.816 / 4 = 3.454, P = exp(-3.454 / 2) = 0.1778.
  c.axes = 2;
  EXPECT_NEAR(outlier_probability(c, 2.0 * c.measurement_sigma_m), std::exp(-13.816 / 8.0), 1e-4);
}

TEST(OutlierProbability, ExpectedTimeToARunOfGatedFramesIsTheRunLengthMean) {
  // A fair coin: 2^(n+1) - 2 tosses on average for n heads in a row; n = 5 -> 62 frames, 0.62 s at 100 Hz.
  const EstimatorConfig c = one_axis(100.0, 0.0);
  ASSERT_EQ(c.max_consecutive_outliers, 5);
  EXPECT_NEAR(expected_time_to_false_divergence_s(c, 100.0, 0.5), 0.62, 1e-12);
  EXPECT_TRUE(std::isinf(expected_time_to_false_divergence_s(c, 100.0, 0.0)));
}

}  // namespace
}  // namespace ema::control::estimation
