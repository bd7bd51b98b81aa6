#include "control/reference_shaper.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ema::control {
namespace {

constexpr double kDt = 1e-3;

TEST(ReferenceShaper, StaysWithinSpeedAndAccelerationLimitsWhateverTheOperatorDoes) {
  const ShaperLimits lim{2e-3, 2e-2};
  ReferenceShaper s(lim, 2, kDt);
  s.reset(AxisVector::Zero());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-1.5, 1.5);  // beyond full deflection too
  AxisVector defl = AxisVector::Zero();
  for (int i = 0; i < 200000; ++i) {
    if (i % 37 == 0) defl = AxisVector(d(rng), d(rng), 0.0);  // abrupt stick moves
    const Reference& r = s.step_rate(defl, (i / 500) % 3 != 0);
    // The bounds are exact for the continuous filter (header comment); allow only rounding.
    ASSERT_LE(r.velocity_mps.norm(), lim.max_speed_mps * (1 + 1e-12)) << i;
    ASSERT_LE(r.accel_mps2.norm(), lim.max_accel_mps2 * (1 + 1e-12)) << i;
  }
}

TEST(ReferenceShaper, SpeedNeverExceedsTheRequest) {
  // A half deflection requests half the speed limit; the filter's non-negative impulse response cannot
  // overshoot it (every limit only ever reduces a request).
  ReferenceShaper s({2e-3, 2e-2}, 1, kDt);
  s.reset(AxisVector::Zero());
  for (int i = 0; i < 5000; ++i) {
    const Reference& r = s.step_rate(AxisVector(0.5, 0, 0), true);
    ASSERT_LE(r.velocity_mps[0], 1e-3 * (1 + 1e-12));
    ASSERT_GE(r.velocity_mps[0], 0.0);
  }
  EXPECT_NEAR(s.reference().velocity_mps[0], 1e-3, 1e-9);  // settles at the request after 5 s
}

TEST(ReferenceShaper, ReferenceIsTwiceContinuouslyDifferentiable) {
  // a' = wn^2 (v_t - v) - 2 wn a is bounded by wn^2 * 2 v_max + 2 wn a_max, so a changes by at most that
  // times dt per step however abruptly the stick moves: y_d'' is continuous (C^2).
  const ShaperLimits lim{2e-3, 2e-2};
  ReferenceShaper s(lim, 1, kDt);
  s.reset(AxisVector::Zero());
  const double wn = s.natural_frequency_rad_s();
  const double max_da = (wn * wn * 2 * lim.max_speed_mps + 2 * wn * lim.max_accel_mps2) * kDt;
  double prev_a = 0.0;
  for (int i = 0; i < 6000; ++i) {
    const double defl = (i / 1000) % 2 ? -1.0 : 1.0;  // full reversal every second
    const Reference& r = s.step_rate(AxisVector(defl, 0, 0), true);
    ASSERT_LE(std::abs(r.accel_mps2[0] - prev_a), max_da) << i;
    prev_a = r.accel_mps2[0];
  }
}

TEST(ReferenceShaper, PositionIsTheIntegralOfVelocity) {
  // Trapezoidal integration of the sampled velocity must match the exact position within O(dt^2 a).
  ReferenceShaper s({2e-3, 2e-2}, 1, kDt);
  s.reset(AxisVector(1e-3, 0, 0));
  double p = 1e-3, v_prev = 0.0;
  for (int i = 0; i < 3000; ++i) {
    const Reference& r = s.step_rate(AxisVector(i < 1500 ? 1.0 : -0.3, 0, 0), true);
    p += 0.5 * (v_prev + r.velocity_mps[0]) * kDt;
    v_prev = r.velocity_mps[0];
  }
  EXPECT_NEAR(s.reference().position_m[0], p, 1e-8);
}

TEST(ReferenceShaper, ReleasedDeadmanBringsTheReferenceToAStop) {
  ReferenceShaper s({2e-3, 2e-2}, 1, kDt);
  s.reset(AxisVector::Zero());
  for (int i = 0; i < 2000; ++i) s.step_rate(AxisVector(1, 0, 0), true);
  for (int i = 0; i < 3000; ++i) s.step_rate(AxisVector(1, 0, 0), false);
  EXPECT_NEAR(s.reference().velocity_mps[0], 0.0, 1e-9);
}

TEST(ReferenceShaper, WaypointModeArrivesWithinLimits) {
  const ShaperLimits lim{2e-3, 2e-2};
  ReferenceShaper s(lim, 2, kDt);
  s.reset(AxisVector::Zero());
  const AxisVector target(3e-3, -2e-3, 0);
  for (int i = 0; i < 20000; ++i) {
    const Reference& r = s.step_to(target);
    ASSERT_LE(r.velocity_mps.norm(), lim.max_speed_mps * (1 + 1e-12));
    ASSERT_LE(r.accel_mps2.norm(), lim.max_accel_mps2 * (1 + 1e-12));
  }
  EXPECT_NEAR((s.reference().position_m - target).norm(), 0.0, 1e-7);
}

}  // namespace
}  // namespace ema::control
