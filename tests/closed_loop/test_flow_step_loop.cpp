// A step in the flow under the loop, with the shipped estimator tuning and a slow tracker: eq. 30 halves
// the flow at 12 s, the EKF must follow it without declaring itself diverged, and the run is tracked.
#include "closed_loop/sim_fixture.hpp"
#include "tests/support/scenario_file.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

namespace ema::testing {
namespace {

/// The shipped 1-axis scenario (20 s, joystick, v0 = 3 mm/s) with eq. 30's flow and a tracker of rate_hz
/// and latency_s, the estimator told the tracker's figures as a bench configures them; every other
/// estimator setting, the innovation gate and the health limits (derived from the tracker) as shipped.
firmware::Scenario halved_flow(double rate_hz, double latency_s) {
  char lines[400];
  std::snprintf(lines, sizeof lines,
                "profile = \"eq30\"\nmean_mps = 0.003\n[sim.sensor]\nrate_hz = %g\nlatency_s = %g\n"
                "[estimator]\nmeasurement_rate_hz = %g\nmax_latency_s = %g\n",
                rate_hz, latency_s, rate_hz, latency_s);
  const std::string path = scenario_with(EMA_CONFIG_DIR, "feasible_eq29_1d.toml", "sim.flow", lines);
  firmware::Scenario cfg = firmware::load_scenario(path);
  std::filesystem::remove(path);
  return cfg;
}

// At 12 s the mean flow drops from 3 to 1.5 mm/s and the pulse halves. The filter's flow random walk
// (2e-9 m^2/s^3 in base.toml: 45 um/s of spread per second) cannot follow that, so the prediction runs
// 1.5 mm/s fast: at 30 Hz 50 um per frame against an innovation 1-sigma of about 12 um, beyond the 99.9 %
// gate from the first frame after the step. Two gated frames in a row re-open the flow, five would be
// divergence (the estimator fault, which latches). The re-opened flow must be the flow's one scale,
// taken from the newest accepted frame: re-opened at the gated frame's own cycle with mean and pulse
// apart, the next frames split the step between them (a mean of -2 mm/s), the law fed that forward and
// the filter declared divergence (at 12.2 s with no latency). After the re-open the flow
// converges as from a wrong start, within half a cardiac period (the convergence test's stated time,
// control/estimation/tests): from 12.1 + 0.5 s to the release at 17 s its error stays within 10 % of v0.
TEST(FlowStepLoop, HalvedFlowSeenByASlowTrackerIsFollowedWithoutAFault) {
  for (const double latency_s : {0.0, 0.010, 0.030}) {
    const firmware::Scenario cfg = halved_flow(30.0, latency_s);
    const SimRun r = run(cfg);
    EXPECT_EQ(r.summary.fault_flags, 0u) << "latency " << latency_s;
    EXPECT_EQ(r.summary.verdict, firmware::Verdict::kTracked) << r.summary.reason;
    double worst = 0.0;
    for (const firmware::LogRow& s : r.samples) {
      const double t = control::to_seconds(s.record.t_ns);
      if (t < 12.6 || t > 17.0 || !running(s)) continue;
      worst = std::max(worst, std::abs(s.record.vfhat_mps[0] - s.truth->flow_mps[0]));
    }
    std::printf("30 Hz, %.0f ms: flow error from 12.6 s to 17 s at most %.0f um/s, RMS tracking error %.1f um\n",
                1e3 * latency_s, 1e6 * worst, 1e6 * r.summary.rms_error_m);
    EXPECT_LT(worst, 0.1 * 0.003) << "latency " << latency_s;
  }
}

}  // namespace
}  // namespace ema::testing
