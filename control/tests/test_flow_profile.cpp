// The heart-rate profile and the harmonic waveform of control/flow.hpp: against independent evaluations,
// the drift's rate, and the seeded variability within its bounds.
#include "control/flow.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace ema::control {
namespace {

constexpr double kPi = std::numbers::pi;

FlowProfile eq29(double mean_mps) {
  FlowProfile f;
  f.kind = FlowKind::kPulsatile;
  f.mean_mps = mean_mps;
  return f;
}

TEST(FlowProfile, DefaultIsEquation29AsBeforeBitForBit) {
  // Rate constant, no variability, no harmonics: the same expression as eq. 29 always had, so the same
  // double (the closed-loop tests and the comparison depend on it).
  const FlowProfile f = eq29(0.003);
  for (int i = 0; i < 100000; ++i) {
    const double t = i * 1.7e-4;
    EXPECT_EQ(f.velocity_mps(t), 0.003 * (1.0 + 1.15 * std::sin(2.0 * std::numbers::pi * 1.0 * t))) << t;
  }
}

TEST(FlowProfile, HarmonicWaveformMatchesAnIndependentEvaluation) {
  // v0 (1 + A1 sin(phi) + A2 sin(2 phi + th2) + A3 sin(3 phi + th3)) at a constant 1.3 Hz, evaluated here
  // with the angle-sum identity sin(k phi + th) = sin(k phi) cos(th) + cos(k phi) sin(th): other roundings,
  // the same value to a few ulp.
  FlowProfile f = eq29(0.003);
  f.pulse_amplitude = 0.6;
  f.pulse_frequency_hz = 1.3;
  f.harmonic_amplitude = {0.3, 0.15, 0.0, 0.0};
  f.harmonic_phase_rad = {0.7, -1.2, 0.0, 0.0};
  for (int i = 0; i < 2000; ++i) {
    const double t = i * 3.1e-3, phi = 2.0 * kPi * 1.3 * t;
    const double h2 = std::sin(2 * phi) * std::cos(0.7) + std::cos(2 * phi) * std::sin(0.7);
    const double h3 = std::sin(3 * phi) * std::cos(-1.2) + std::cos(3 * phi) * std::sin(-1.2);
    const double expected = 0.003 * (1.0 + 0.6 * std::sin(phi) + 0.3 * h2 + 0.15 * h3);
    EXPECT_NEAR(f.velocity_mps(t), expected, 1e-15) << t;
  }
}

TEST(FlowProfile, PeakBoundsTheWaveformWithinATenthOfAPercent) {
  // With harmonics the peak is an upper bound within 0.1 %: at least every value on a fine grid of t, and at
  // most 1.001 times the largest of them.
  FlowProfile f = eq29(0.003);
  f.pulse_amplitude = 0.6;
  f.harmonic_amplitude = {0.3, 0.15, 0.05, 0.0};
  f.harmonic_phase_rad = {0.7, -1.2, 2.0, 0.0};
  double largest = 0.0;
  for (int i = 0; i < 100000; ++i) largest = std::max(largest, std::abs(f.velocity_mps(i * 1e-5)));
  EXPECT_GE(f.peak_mps(), largest);
  EXPECT_LE(f.peak_mps(), 1.001 * largest);
}

TEST(FlowProfile, DriftingRateIsLinearAndStopsAtTheBound) {
  // f_n(t) = f0 + r t: from 1.0 Hz at 0.02 Hz/s, 1.2 Hz at 10 s; it reaches 2.0 Hz at t = 50 s and stays.
  FlowProfile f = eq29(0.003);
  f.rate_drift_hz_per_s = 0.02;
  EXPECT_DOUBLE_EQ(f.heart_rate_hz(0.0), 1.0);
  EXPECT_DOUBLE_EQ(f.heart_rate_hz(10.0), 1.2);
  EXPECT_DOUBLE_EQ(f.heart_rate_hz(50.0), 2.0);
  EXPECT_DOUBLE_EQ(f.heart_rate_hz(80.0), 2.0);
  f.rate_drift_hz_per_s = -0.01;  // down to 0.8 Hz at t = 20 s
  EXPECT_DOUBLE_EQ(f.heart_rate_hz(10.0), 0.9);
  EXPECT_DOUBLE_EQ(f.heart_rate_hz(30.0), 0.8);
}

TEST(FlowProfile, PhaseIsTheIntegralOfTheDriftingRate) {
  // The phase is 2 pi integral_0^t f_n: its central difference is 2 pi f_n(t) (exact for a quadratic), and
  // at 10 s it is 2 pi (1.0 x 10 + 0.02 x 100 / 2) = 2 pi x 11 beats, not 2 pi f_n(10) 10 = 2 pi x 12.
  // Beyond 50 s (rate held at 2 Hz) the phase advances 2 beats a second from 1.0 x 50 + 0.01 x 2500 = 75.
  FlowProfile f = eq29(0.003);
  f.rate_drift_hz_per_s = 0.02;
  EXPECT_NEAR(f.phase_rad(10.0), 2.0 * kPi * 11.0, 1e-12);
  EXPECT_NEAR(f.phase_rad(60.0), 2.0 * kPi * (75.0 + 2.0 * 10.0), 1e-10);
  for (double t : {0.5, 3.0, 17.25, 49.0, 55.0}) {
    const double h = 1e-4;
    const double rate = (f.phase_rad(t + h) - f.phase_rad(t - h)) / (2.0 * h) / (2.0 * kPi);
    EXPECT_NEAR(rate, f.heart_rate_hz(t), 1e-7) << t;
  }
  // The flow follows the phase: at 10 s it is at the start of beat 11, sin = 0, so v = v0.
  EXPECT_NEAR(f.velocity_mps(10.0), 0.003, 1e-15);
}

/// Instants where the phase crosses 2 pi n, n = 1 .. beats, by bisection on the monotone phase.
std::vector<double> beat_starts(const FlowProfile& f, int beats) {
  std::vector<double> t;
  for (int n = 1; n <= beats; ++n) {
    double lo = t.empty() ? 0.0 : t.back(), hi = lo + 2.0;  // a beat lasts at most 1.2 / 0.8 = 1.5 s
    for (int i = 0; i < 100; ++i) {
      const double mid = 0.5 * (lo + hi);
      (f.phase_rad(mid) < 2.0 * kPi * n ? lo : hi) = mid;
    }
    t.push_back(0.5 * (lo + hi));
  }
  return t;
}

TEST(FlowProfile, BeatVariabilityStaysWithinItsBounds) {
  // eps = 0.08 at a constant 1.25 Hz (nominal beat 0.8 s): beat n starts within eps beats of n / 1.25 s,
  // lasts 1 - 2 eps .. 1 + 2 eps nominal beats (0.672 .. 0.928 s), and its rate is f_n over that span.
  FlowProfile f = eq29(0.003);
  f.pulse_frequency_hz = 1.25;
  f.beat_variability = 0.08;
  f.beat_seed = 42;
  const std::vector<double> t = beat_starts(f, 300);
  double shortest = 1e9, longest = 0.0, largest_offset = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double nominal = static_cast<double>(i + 1) / 1.25;
    largest_offset = std::max(largest_offset, std::abs(t[i] - nominal));
    EXPECT_LE(std::abs(t[i] - nominal), 0.08 * 0.8 + 1e-9) << i;
    if (i == 0) continue;
    const double beat = t[i] - t[i - 1];
    shortest = std::min(shortest, beat);
    longest = std::max(longest, beat);
    EXPECT_NEAR(f.heart_rate_hz(0.5 * (t[i] + t[i - 1])), 1.0 / beat, 1e-6) << i;
  }
  EXPECT_GE(shortest, (1.0 - 2 * 0.08) * 0.8 - 1e-9);
  EXPECT_LE(longest, (1.0 + 2 * 0.08) * 0.8 + 1e-9);
  // The variability is there: 300 uniform offsets over [-eps, eps] reach beyond eps / 2 (the chance that
  // none does is 2^-300), and the beats' lengths spread.
  EXPECT_GT(largest_offset, 0.5 * 0.08 * 0.8);
  EXPECT_GT(longest - shortest, 0.08 * 0.8);
}

TEST(FlowProfile, BeatVariabilityIsReproducibleFromItsSeed) {
  FlowProfile a = eq29(0.003);
  a.beat_variability = 0.05;
  a.rate_drift_hz_per_s = 0.01;
  a.beat_seed = 7;
  FlowProfile b = a;  // the same seed: the same rhythm, evaluated in another order
  FlowProfile c = a;
  c.beat_seed = 8;
  double differs = 0.0;
  for (int i = 4000; i >= 0; --i) {
    const double t = i * 5e-3;
    EXPECT_EQ(a.velocity_mps(t), b.velocity_mps(t)) << t;
    differs = std::max(differs, std::abs(a.phase_rad(t) - c.phase_rad(t)));
  }
  EXPECT_GT(differs, 0.01);  // another seed, another rhythm
}

TEST(FlowProfile, PhaseIsContinuousAndIncreasingAcrossBeats) {
  // Sampled every 1 ms over 60 s with drift and variability, the phase never steps back and never jumps by
  // more than 2 pi f_max dt (f_max = 2 Hz / (1 - 2 eps)).
  FlowProfile f = eq29(0.003);
  f.pulse_frequency_hz = 1.0;
  f.rate_drift_hz_per_s = 0.01;
  f.beat_variability = 0.1;
  double prev = f.phase_rad(0.0);
  EXPECT_EQ(prev, 0.0);
  for (int i = 1; i <= 60000; ++i) {
    const double p = f.phase_rad(i * 1e-3);
    ASSERT_GT(p, prev) << i;
    ASSERT_LT(p - prev, 2.0 * kPi * 2.0 / 0.8 * 1e-3 + 1e-12) << i;
    prev = p;
  }
}

}  // namespace
}  // namespace ema::control
