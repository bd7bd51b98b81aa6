// The heart rate is tracked online from a prior: lock time, unknown and drifting rates, harmonics.
#include "control/chi_square.hpp"
#include "control/estimation/ekf_state_estimator.hpp"
#include "plant_sim.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>

namespace ema::control::estimation {
namespace {

using testing::Heartbeat;

struct HeartRun {
  double flow_rms_mps = 0.0;      // over the cycles after settle_s
  double velocity_rms_mps = 0.0;  // over the cycles after settle_s
  double locked_at_s = 0.0;       // from then on |f^ - f| <= tolerance at every cycle
  double final_rate_hz = 0.0;
  bool ever_diverged = false;
  double nis_mean = 0.0;  // mean NIS of the accepted frames after settle_s
  long nis_frames = 0;
};

// One vessel axis, 100 Hz tracker, 10 ms latency, 10 um noise, the test gradient. known_rate hands the
// filter the truth's rate every cycle (the reference run); otherwise it tracks from cfg.heart_rate_hz.
HeartRun run(EstimatorConfig cfg, const Heartbeat& hb, double duration_s, double settle_s, bool known_rate,
             double tolerance_hz = 0.01) {
  testing::SimSettings s;
  s.heartbeat = hb;
  testing::PlantSim sim(s, 29u);
  cfg.axes = 1;
  EkfStateEstimator est(cfg);
  est.reset(sim.capture());
  AxisVector u = testing::test_gradient(0.0);
  HeartRun r;
  double sf = 0.0, sv = 0.0, nis = 0.0;
  long n = 0;
  const auto cycles = static_cast<long>(duration_s * 1000.0);
  for (long k = 1; k <= cycles; ++k) {
    if (known_rate) est.set_heart_rate_hz(hb.rate_hz(to_seconds(sim.now_ns())));
    const auto result = testing::run_cycle(sim, est, u);
    const double t = to_seconds(sim.now_ns());
    u = testing::test_gradient(t);
    r.ever_diverged = r.ever_diverged || est.health().diverged;
    if (std::abs(est.heart_rate_hz() - hb.rate_hz(t)) > tolerance_hz) r.locked_at_s = t;
    if (t < settle_s) continue;
    const double ef = est.estimate().flow_mps(0) - sim.flow_mps(0);
    const double ev = est.estimate().velocity_mps(0) - sim.truth()[0].s.velocity_mps;
    sf += ef * ef;
    sv += ev * ev;
    ++n;
    if (result && *result == MeasurementResult::kAccepted) {
      nis += est.health().nis;
      ++r.nis_frames;
    }
  }
  r.flow_rms_mps = std::sqrt(sf / static_cast<double>(n));
  r.velocity_rms_mps = std::sqrt(sv / static_cast<double>(n));
  r.final_rate_hz = est.heart_rate_hz();
  r.nis_mean = r.nis_frames > 0 ? nis / static_cast<double>(r.nis_frames) : 0.0;
  return r;
}

// Eq. 29's shape with a second harmonic (0.4 of the first, phase 0.5 rad) at a heart rate of
// rate_start_hz drifting linearly to rate_end_hz over 16 s.
Heartbeat heartbeat(double rate_start_hz, double rate_end_hz) {
  Heartbeat hb;
  hb.a2 = 0.4;
  hb.phase2_rad = 0.5;
  hb.rate_start_hz = rate_start_hz;
  hb.rate_end_hz = rate_end_hz;
  hb.drift_s = 16.0;
  return hb;
}

EstimatorConfig two_harmonics(double lock_s = 1.0) {
  EstimatorConfig cfg;
  cfg.harmonics = 2;
  cfg.heart_rate_lock_s = lock_s;
  return cfg;
}

// [1] x > 2 with (x - 1) exp(-x) = ratio (< exp(-2)): the decaying tail of the critically damped loop's
// error e0 (1 - x) exp(-x), x = t / tau, falling to ratio e0. Bisection: the tail decreases on x > 2.
double tail_crossing(double ratio) {
  double lo = 2.0, hi = 60.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    ((mid - 1.0) * std::exp(-mid) > ratio ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Lock time from the gain. Once the filter follows the flow's phasor, the turns its updates give the
// fundamental over a frame period T average (w - w^) T (rate_tracker.hpp), and the loop's error obeys
// e'' + (2 / tau) e' + e / tau^2 = 0: e(t) = e0 (1 - t / tau) exp(-t / tau). From the prior 1.0 Hz to a
// heart at 1.3 Hz (no octave: 1.3 < 2 x 1.0), e0 = 0.3 Hz; the overshoot e0 exp(-2) = 0.041 Hz at 2 tau
// exceeds the tolerance 0.02 Hz (well above the few mHz a locked loop wanders), so the error last leaves
// the tolerance on the tail, at x tau with (x - 1) exp(-x) = 0.02 / 0.3: x = 3.69. The phasor is followed
// after at most one cardiac period of the prior (1 s: the convergence test separates mean and harmonic in
// half of it), so the tracker is locked for good by 1 s + 3.69 tau, and not before 3.69 tau, which even an
// instant acquisition needs. Both for tau = 1 s and 2 s: the time scales with the gain.
TEST(HeartRate, LocksFromAWrongPriorWithinTheTimeItsGainSets) {
  const double x = tail_crossing(0.02 / 0.3);
  for (const double tau : {1.0, 2.0}) {
    const double decay_s = x * tau;
    const HeartRun r = run(two_harmonics(tau), heartbeat(1.3, 1.3), 1.0 + decay_s + 3.0, 1.0, false, 0.02);
    std::printf("tau %.1f s: locked to 1.3 Hz within 0.02 Hz at %.2f s (stated window [%.2f, %.2f] s)\n", tau,
                r.locked_at_s, decay_s, 1.0 + decay_s);
    EXPECT_LE(r.locked_at_s, 1.0 + decay_s) << "tau " << tau;
    EXPECT_GE(r.locked_at_s, decay_s) << "tau " << tau;
    EXPECT_FALSE(r.ever_diverged);
  }
}

// The targets: heart rates across 0.8 .. 2.0 Hz, constant or drifting by 20 % over the run, two
// harmonics, the prior 1.0 Hz. Each cell runs twice, tracking from the prior and with the rate handed in
// every cycle (known), and after 6 s (the lock of the test above, 1 s + x tau with
// (x - 1) exp(-x) = 0.02 Hz / 1 Hz, x = 4.8, for the largest error the range allows, 1 Hz) the tracked filter's RMS flow and
// velocity errors stay within 1.5 times the known-rate filter's: the second-order loop follows a drift
// (here at most 0.4 Hz over 16 s) without a steady lag. No cell may declare divergence. Consistency: a filter whose
// innovations are white with the variance it computes has N times its mean NIS over N frames distributed
// chi-square(N); each cell prints its mean NIS with the two-sided 95 % band and must lie in it (the
// truth has no process noise, so the filter's own noise only lowers the NIS; the band is wide enough
// for that at these densities).
struct Cell {
  double start_hz, end_hz;
};

void check_cells(std::initializer_list<Cell> cells) {
  for (const Cell c : cells) {
    const Heartbeat hb = heartbeat(c.start_hz, c.end_hz);
    const HeartRun tracked = run(two_harmonics(), hb, 16.0, 6.0, false);
    const HeartRun known = run(two_harmonics(), hb, 16.0, 6.0, true);
    const auto n = static_cast<double>(tracked.nis_frames);
    const double lo = chi_square_quantile(n, -1.96) / n, hi = chi_square_quantile(n, 1.96) / n;
    std::printf("heart %.2f -> %.2f Hz: flow RMS %.1f um/s (known rate %.1f), velocity %.1f (%.1f), final "
                "rate %.3f Hz; mean NIS %.3f over %ld frames, 95 %% band [%.3f, %.3f]\n",
                c.start_hz, c.end_hz, tracked.flow_rms_mps * 1e6, known.flow_rms_mps * 1e6,
                tracked.velocity_rms_mps * 1e6, known.velocity_rms_mps * 1e6, tracked.final_rate_hz,
                tracked.nis_mean, tracked.nis_frames, lo, hi);
    EXPECT_LE(tracked.flow_rms_mps, 1.5 * known.flow_rms_mps) << c.start_hz << " -> " << c.end_hz;
    EXPECT_LE(tracked.velocity_rms_mps, 1.5 * known.velocity_rms_mps) << c.start_hz << " -> " << c.end_hz;
    EXPECT_FALSE(tracked.ever_diverged) << c.start_hz << " -> " << c.end_hz;
    EXPECT_GT(tracked.nis_mean, lo);
    EXPECT_LT(tracked.nis_mean, hi);
  }
}

// In CI: the two hardest cells, the range's top (twice the prior: the octave) constant and drifting
// down by 20 % (about 7 s of the dev build).
TEST(HeartRate, UnknownAndDriftingRatesTrackedWithinOneAndAHalfTimesTheKnownRateError) {
  check_cells({Cell{2.0, 2.0}, Cell{2.0, 1.6}});
}

// The whole matrix (about 25 s of the dev build), one command:
//   build/dev/control/estimation/tests/ema_estimation_tests --gtest_also_run_disabled_tests --gtest_filter='HeartRate.*'
TEST(HeartRate, DISABLED_FullMatrixOfRatesAndDrifts) {
  check_cells({Cell{0.8, 0.8}, Cell{1.3, 1.3}, Cell{2.0, 2.0}, Cell{0.8, 0.96}, Cell{2.0, 1.6}, Cell{1.3, 1.04}});
}

// Today's model: one harmonic, the rate known (range of one point). Eq. 29 at 1 Hz is then the model
// exactly, and the tracker can do nothing: the filter is the fixed-rate filter, bit for bit.
TEST(HeartRate, FixedRateRangeReproducesTheFixedRateFilter) {
  EstimatorConfig fixed;
  fixed.heart_rate_min_hz = fixed.heart_rate_max_hz = 1.0;
  EstimatorConfig known = fixed;
  const HeartRun a = run(fixed, heartbeat(1.0, 1.0), 4.0, 1.0, false);
  const HeartRun b = run(known, heartbeat(1.0, 1.0), 4.0, 1.0, true);
  EXPECT_EQ(a.flow_rms_mps, b.flow_rms_mps);
  EXPECT_EQ(a.final_rate_hz, 1.0);
}

}  // namespace
}  // namespace ema::control::estimation
