// The comparison's consistency band and its heart-rate table's known-rate reference.
#include "firmware/sim/sim_session.hpp"
#include "tools/compare/matrix.hpp"

#include <gtest/gtest.h>

#include <string>

namespace ema::compare {
namespace {

// The band of a mean of n chi-square(dof) samples is chi-square(n dof)'s 2.5 % and 97.5 % points over n.
// Against the tables' points (NIST/SEMATECH e-Handbook, critical values of the chi-square distribution):
// chi-square(100) 74.222 and 129.561; chi-square(500) 439.936 and 563.852. Wilson-Hilferty is within
// 0.1 % there.
TEST(CompareConsistency, BandIsTheChiSquarePointsOverTheSampleCount) {
  const auto [lo100, hi100] = Consistency::band(100, 1);
  EXPECT_NEAR(lo100, 74.222 / 100, 1e-3 * 74.222 / 100);
  EXPECT_NEAR(hi100, 129.561 / 100, 1e-3 * 129.561 / 100);
  const auto [lo250, hi250] = Consistency::band(250, 2);  // chi-square(500) over 250
  EXPECT_NEAR(lo250, 439.936 / 250, 1e-3 * 439.936 / 250);
  EXPECT_NEAR(hi250, 563.852 / 250, 1e-3 * 563.852 / 250);
  const auto [lo0, hi0] = Consistency::band(0, 1);
  EXPECT_EQ(lo0, 0.0);
  EXPECT_EQ(hi0, 0.0);
}

// The known-rate reference hands the estimator the plant's true rate after every cycle. At a constant heart
// rate that is nearly the filter whose rate range is that one point (heart_rate_min_hz = max_hz = the
// rate): both rotate the harmonics at the true rate with no rate uncertainty (no phase diffusion). They
// differ only where the known-rate filter's loop, free in [0.8, 2.0] Hz, moves the rate between two
// hand-ins (on the frames its latency makes it replay within a cycle), a few turns of 2 / tau each, so
// their RMS errors agree to well within 1 %; tracking from the prior 1.0 Hz instead starts 0.4 Hz off,
// which costs the first seconds' lock (the estimator's tests) and more than 10 % of the RMS.
TEST(CompareHeart, KnownRateIsTheFilterFixedAtTheTrueRate) {
  const firmware::Scenario base = firmware::load_scenario(std::string(EMA_CONFIG_DIR) + "/feasible_eq29_1d.toml");
  const HeartCell cell{1.4, 1.4};
  const firmware::RunSummary known = firmware::run_simulation(configure_heart(base, cell, HeartVariant::kKnown));
  firmware::Scenario fixed = configure_heart(base, cell, HeartVariant::kTracked);
  fixed.kalman.heart_rate_hz = fixed.kalman.heart_rate_min_hz = fixed.kalman.heart_rate_max_hz = 1.4;
  const firmware::RunSummary pinned = firmware::run_simulation(fixed);
  const firmware::RunSummary tracked = firmware::run_simulation(configure_heart(base, cell, HeartVariant::kTracked));
  EXPECT_NEAR(known.rms_error_m, pinned.rms_error_m, 0.01 * pinned.rms_error_m);
  EXPECT_GT(tracked.rms_error_m, 1.1 * known.rms_error_m);
  EXPECT_EQ(known.fault_flags, 0u);
}

}  // namespace
}  // namespace ema::compare
