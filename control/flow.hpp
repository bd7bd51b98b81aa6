// Blood velocity profiles: the seed paper's eqs. 29 and 30 and constant flow, with a heart rate that may
// drift and vary from beat to beat, and a waveform that may carry harmonics (docs/physics.md section 1).
//
//   v_f(t) = v0 (1 + A1 sin(phi(t)) + sum_{k=2..} A_k sin(k phi(t) + theta_k)),   phi(t) = 2 pi integral_0^t f
//
// The phase is the integral of the instantaneous heart rate f, not 2 pi f(t) t: with a drifting rate the
// latter would add t f'(t) to the rate and jump at every change of f. By default (rate constant, no
// variability, no harmonics) it is eq. 29, evaluated as before: v0 (1 + A1 sin(2 pi f0 t)).
//
// The nominal rate f_n(t) = f0 + r t drifts linearly and stops at kMinHeartRateHz or kMaxHeartRateHz,
// so its integral is, with t_b the instant it reaches the bound f_b (t_b = infinity while it does not),
//   m(t) = f0 t + r t^2 / 2                       for t <= t_b,
//   m(t) = f0 t_b + r t_b^2 / 2 + f_b (t - t_b)   beyond,          [beats]
// the nominal beat count. Beat-to-beat variability moves the start of beat n (n >= 1) from m = n to
// m_n = n + eps xi_n, xi_n uniform in [-1, 1] drawn from the seed and n alone (m_0 = 0), and the phase runs
// linearly in m across each beat:
//   phi(t) = 2 pi (n + (m(t) - m_n) / (m_{n+1} - m_n))   for m_n <= m(t) < m_{n+1}.
// phi is continuous (2 pi n at each m_n), increasing, and its rate is f(t) = f_n(t) / (m_{n+1} - m_n):
// each beat spans between 1 - 2 eps and 1 + 2 eps nominal beats, so its rate lies within
// f_n / (1 + 2 eps) .. f_n / (1 - 2 eps), and its start within eps nominal beats of the nominal one (the
// rhythm wanders around the nominal and never drifts away from it). With eps < 1/2 the beat holding m is
// floor(m) or a neighbour, so the evaluation is O(1) and needs no state: the profile is a function of t.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace ema::control {

enum class FlowKind {
  kConstant,    ///< v_f(t) = v0
  kPulsatile,   ///< eq. 29: v_f(t) = v0 (1 + 1.15 sin(2 pi t)), with the heart rate and harmonics below
  kPulsatileHalved,  ///< eq. 30: eq. 29, halved for t >= halve_after_s
};

inline constexpr double kMinHeartRateHz = 0.8;  ///< [Hz] slowest heart rate a profile drifts to (48 /min)
inline constexpr double kMaxHeartRateHz = 2.0;  ///< [Hz] fastest (120 /min)
inline constexpr double kMaxBeatVariability = 0.1;  ///< [beat] largest eps (beats then last 0.8 .. 1.2 nominal beats)
inline constexpr int kMaxFlowHarmonics = 4;     ///< harmonics beyond the fundamental: orders 2 .. 5

/// A blood velocity profile along the vessel axis.
struct FlowProfile {
  FlowKind kind = FlowKind::kConstant;
  double mean_mps = 0.035;          ///< [m/s] v0
  double pulse_amplitude = 1.15;    ///< [1] A1, relative amplitude of the fundamental
  double pulse_frequency_hz = 1.0;  ///< [Hz] f0, the heart rate at t = 0
  double halve_after_s = 12.0;      ///< [s] eq. 30 only
  double rate_drift_hz_per_s = 0.0;  ///< [Hz/s] r, linear drift of the nominal rate (stops at 0.8 or 2.0 Hz)
  double beat_variability = 0.0;     ///< [beat] eps in [0, kMaxBeatVariability]: 0 = every beat nominal
  std::uint64_t beat_seed = 1;       ///< seed of the beat-to-beat variability
  /// [1] A_k of harmonic k = 2 .. kMaxFlowHarmonics + 1 (entry k - 2), relative to v0 as A1 is
  std::array<double, kMaxFlowHarmonics> harmonic_amplitude{};
  /// [rad] theta_k of harmonic k (entry k - 2), against the fundamental's sine
  std::array<double, kMaxFlowHarmonics> harmonic_phase_rad{};

  /// [m/s] Flow velocity at time t_s.
  double velocity_mps(double t_s) const {
    if (kind == FlowKind::kConstant) return mean_mps;
    const double phase = phase_rad(t_s);
    double pulse = pulse_amplitude * std::sin(phase);
    static_assert(kMaxFlowHarmonics == 4, "the test below names every harmonic");
    if (harmonic_amplitude[0] != 0.0 || harmonic_amplitude[1] != 0.0 || harmonic_amplitude[2] != 0.0 ||
        harmonic_amplitude[3] != 0.0)
      pulse += harmonics(phase);
    double v = mean_mps * (1.0 + pulse);
    if (kind == FlowKind::kPulsatileHalved && t_s >= halve_after_s) v *= 0.5;
    return v;
  }

  /// [rad] Cardiac phase phi(t_s): 2 pi times the beats since t = 0 (the formulas above). Before t = 0 the
  /// rate is f0.
  double phase_rad(double t_s) const {
    if (rate_drift_hz_per_s == 0.0 && beat_variability == 0.0) return 2.0 * std::numbers::pi * pulse_frequency_hz * t_s;
    return varied_phase_rad(t_s);
  }

  /// [1] sum_k A_k sin(k phase + theta_k) over the harmonics k >= 2.
  double harmonics(double phase_rad) const {
    double sum = 0.0;
    for (int h = 0; h < kMaxFlowHarmonics; ++h) {
      const auto i = static_cast<std::size_t>(h);
      if (harmonic_amplitude[i] != 0.0) sum += harmonic_amplitude[i] * std::sin((h + 2) * phase_rad + harmonic_phase_rad[i]);
    }
    return sum;
  }

  /// [rad] phase_rad() with a drifting or varying rate: the integral of the rate (the formulas above).
  double varied_phase_rad(double t_s) const {
    constexpr double kTwoPi = 2.0 * std::numbers::pi;
    const double m = nominal_beats(t_s);
    if (beat_variability == 0.0 || m < 0.0) return kTwoPi * m;
    const auto n = beat_holding(m);
    const double start = beat_start(n), end = beat_start(n + 1);
    return kTwoPi * (static_cast<double>(n) + (m - start) / (end - start));
  }

  /// [Hz] The nominal heart rate f_n(t_s) = f0 + r t, held at kMaxHeartRateHz (r > 0) or kMinHeartRateHz
  /// (r < 0) once it drifts there (f0 where r = 0, whatever f0).
  double nominal_rate_hz(double t_s) const {
    const double r = rate_drift_hz_per_s, f = pulse_frequency_hz + r * t_s;
    if (r == 0.0 || t_s <= 0.0) return pulse_frequency_hz;
    return r > 0.0 ? std::min(kMaxHeartRateHz, f) : std::max(kMinHeartRateHz, f);
  }

  /// [Hz] The instantaneous heart rate d phi / dt / (2 pi) at t_s: f_n(t) / (m_{n+1} - m_n).
  double heart_rate_hz(double t_s) const {
    const double f = nominal_rate_hz(t_s);
    if (beat_variability == 0.0 || t_s < 0.0) return f;
    const auto n = beat_holding(nominal_beats(t_s));
    return f / (beat_start(n + 1) - beat_start(n));
  }

  /// [m/s] Largest flow speed the profile reaches: |v0| (1 + |A1|) with the fundamental alone; with
  /// harmonics an upper bound of |v0| max |1 + pulse(phi)| over one beat, within 0.1 % of it.
  double peak_mps() const {
    if (kind == FlowKind::kConstant) return std::abs(mean_mps);
    bool harmonics = false;
    for (const double a : harmonic_amplitude) harmonics = harmonics || a != 0.0;
    if (!harmonics) return std::abs(mean_mps) * (1.0 + std::abs(pulse_amplitude));
    // The waveform is 2 pi-periodic in phi whatever the rate. Sampled at N points, its maximum exceeds the
    // largest sample by at most L pi / N, L = |A1| + sum k |A_k| bounding |d pulse / d phi|.
    constexpr int kSamples = 4096;
    double lipschitz = std::abs(pulse_amplitude), largest = 0.0;
    for (int h = 0; h < kMaxFlowHarmonics; ++h) lipschitz += (h + 2) * std::abs(harmonic_amplitude[static_cast<std::size_t>(h)]);
    for (int i = 0; i < kSamples; ++i) {
      const double phase = 2.0 * std::numbers::pi * i / kSamples;
      double pulse = pulse_amplitude * std::sin(phase);
      for (int h = 0; h < kMaxFlowHarmonics; ++h) {
        const auto j = static_cast<std::size_t>(h);
        pulse += harmonic_amplitude[j] * std::sin((h + 2) * phase + harmonic_phase_rad[j]);
      }
      largest = std::max(largest, std::abs(1.0 + pulse));
    }
    return std::abs(mean_mps) * (largest + lipschitz * std::numbers::pi / kSamples);
  }

  /// [1] xi_n in [-1, 1] of beat n >= 1: a splitmix64 hash of the seed and n, so any beat is drawn in O(1)
  /// and the same seed gives the same rhythm.
  double beat_offset(std::int64_t n) const {
    std::uint64_t z = beat_seed + 0x9e3779b97f4a7c15ULL * static_cast<std::uint64_t>(n);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-52 - 1.0;  // 53 bits over [0, 2), shifted to [-1, 1)
  }

  /// [beat] m_n, where beat n starts on the nominal beat count: n + eps xi_n, and m_0 = 0.
  double beat_start(std::int64_t n) const {
    if (n <= 0) return static_cast<double>(n);
    return static_cast<double>(n) + beat_variability * beat_offset(n);
  }

 private:
  /// [beat] m(t_s) = integral_0^t f_n: the nominal beats since t = 0.
  double nominal_beats(double t_s) const {
    const double f0 = pulse_frequency_hz, r = rate_drift_hz_per_s;
    if (r == 0.0 || t_s <= 0.0) return f0 * t_s;
    const double bound = r > 0.0 ? kMaxHeartRateHz : kMinHeartRateHz;
    const double t_b = std::max(0.0, (bound - f0) / r);  // f0 beyond the bound already: held from t = 0
    if (t_s <= t_b) return f0 * t_s + 0.5 * r * t_s * t_s;
    return f0 * t_b + 0.5 * r * t_b * t_b + bound * (t_s - t_b);
  }

  /// The beat n with m_n <= m < m_{n+1}: floor(m) or a neighbour, since |m_n - n| <= eps < 1/2.
  std::int64_t beat_holding(double m) const {
    auto n = static_cast<std::int64_t>(std::floor(m));
    if (m < beat_start(n)) --n;
    else if (m >= beat_start(n + 1)) ++n;
    return n;
  }
};

}  // namespace ema::control
