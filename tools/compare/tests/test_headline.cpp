// The comparison's headline cell, in virtual time (deterministic: seeded noise, no wall clock): 100 Hz
// tracker, 10 ms latency, sigma = 10 um, eq. 29 flow at v0 = 3 mm/s, one axis.
//
// Why the GLC should win, and by about the factor 3 of the target: the PID knows nothing of the flow, so
// the cardiac pulse of eq. 29 (amplitude 1.15 v0 = 3.45 mm/s at 1 Hz) is an acceleration disturbance of
// amplitude -a1 * 3.45 mm/s = 0.53 m/s^2 that only its feedback rejects. On the plant at rest its error
// transfer is E/D = s / (s^3 + c2 s^2 + c1 s + c0) with c = (200, 7643, 82224) (pid_baseline.hpp gains);
// at w = 2 pi rad/s, |s^3 + ...| = |74328 + 47773j| = 88,400, so the pulse alone leaves an error of
// amplitude 0.53 * 6.28 / 88,400 = 38 um, RMS 27 um. The GLC cancels the drag at the estimated flow, so
// its error is the estimator's, about 10 um (9.5 um in the shipped-scenario figures): a ratio near 3, the
// margin this test holds the comparison to.
#include "tools/compare/matrix.hpp"

#include <gtest/gtest.h>

#include <string>

namespace ema::compare {
namespace {

TEST(CompareHeadline, GlcWithEkfWithin25umAndThreeTimesBetterThanPid) {
  const firmware::Scenario base =
      firmware::load_scenario(std::string(EMA_CONFIG_DIR) + "/feasible_eq29_1d.toml");
  const Cell cell = headline_cell(1);
  const Result glc = run_cell(base, cell, Variant::kEkfFlow);
  const Result pid = run_cell(base, cell, Variant::kPid);
  RecordProperty("glc_ekf_rms_m", std::to_string(glc.summary.rms_error_m));
  RecordProperty("pid_rms_m", std::to_string(pid.summary.rms_error_m));
  EXPECT_FALSE(glc.faulted);
  EXPECT_FALSE(pid.faulted);
  EXPECT_GT(glc.closed_loop_s, 19.0);
  EXPECT_LE(glc.summary.rms_error_m, 25e-6);
  EXPECT_GE(pid.summary.rms_error_m, 3.0 * glc.summary.rms_error_m);
}

}  // namespace
}  // namespace ema::compare
