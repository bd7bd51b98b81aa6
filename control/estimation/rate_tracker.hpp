// The heart-rate tracker: a frequency-locked loop on the filter's fundamental harmonic.
//
// The filter's harmonics rotate at its estimate w^ of the heart rate (axis_ekf.hpp). When the heart beats
// at w instead, the flow's phasor, seen in the model's rotating frame, turns at w - w^; the filter can
// only follow it through its updates, so each position update turns the fundamental's phasor (c1, s1)
// on top of the model's rotation. Over a frame period T those extra turns average (w - w^) T once the
// phasor is followed (docs/estimator.md, "Heart rate"): a measurement e T of the rate error e = w - w^.
// The loop is of second order, so that a drifting heart rate is followed without lag:
//
//   w^ <- clamp(w^ + 2 dphi / tau + r T, w_min, w_max),   r <- r + dphi / tau^2
//
// i.e. dw^/dt = 2 e / tau + r, dr/dt = e / tau^2: e'' + (2 / tau) e' + e / tau^2 = w'', critically damped
// at 1 / tau (tau = heart_rate_lock_s). From an error e0 the error is e0 (1 - t / tau) exp(-t / tau): it
// crosses zero at tau, overshoots by e0 exp(-2) at 2 tau and decays; a ramp w' = const leaves no
// steady error. The turn is taken over every axis that carries the harmonics (one heart drives them
// all), from every harmonic whose phasor's power is well above its own variance (a constant flow has no
// phase to lock to); without such a phase the loop holds.
//
// While the rate is uncertain the phasor's phase is too: the tracker keeps a bound b on |w - w^|, the
// prior range's reach from the prior at first, shrinking by exp(-T / tau) with every update that turned
// the loop (the loop's decay rate; it only sets how fast the extra noise fades). Between two updates a
// rate error of b turns the phasor by b T, which the next update corrects: as a phase diffusion that is b^2 T [rad^2/s] (variance (b T)^2 per period T), which the
// filter adds along the phasor's direction of rotation (axis_ekf.cpp). So the filter follows a phasor
// turning at up to b in its frame while the loop acquires, and returns to its own process noise once
// locked.
//
// Calling context: called from the filter's prediction and update, on the real-time thread;
// allocation-free.
#pragma once

#include "control/estimation/estimator_config.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace ema::control::estimation {

/// Sums, over the axes of one update, the turn of each harmonic's phasor and its power.
class PhaseDetector {
 public:
  /// Adds harmonic k (1-based) of one axis: its phasor before (cq, sq) and after (cp, sp) the position
  /// update [m/s], and the prior's variance of it, P_cc + P_ss [m^2/s^2].
  void add(int k, double cq, double sq, double variance_prior, double cp, double sp) {
    // theta = atan2(c, s) grows at k w (dc/dt = k w s, ds/dt = -k w c); the turn from prior to posterior
    // is arg((s_post + i c_post) conj(s_prior + i c_prior)).
    Sums& h = sums_[static_cast<std::size_t>(k - 1)];
    h.cross += cp * sq - sp * cq;
    h.dot += cp * cq + sp * sq;
    h.power += cq * cq + sq * sq;
    h.variance += variance_prior;
  }

  /// True when harmonic k's power is at least kLockPower times its variance: a phase to lock to.
  bool has_phase(int k) const {
    const Sums& h = sums_[static_cast<std::size_t>(k - 1)];
    return h.power >= kLockPower * h.variance && h.power > 0.0;
  }
  /// [m^2/s^2] Power of harmonic k's phasor over the axes.
  double power(int k) const { return sums_[static_cast<std::size_t>(k - 1)].power; }

  /// [rad] The update's turn of the fundamental, from every harmonic with a phase: harmonic k turns k
  /// times as fast, so turn_k / k estimates it, with a variance proportional to 1 / (k^2 power_k); the
  /// estimates are combined with those weights. nullopt-like: false in `any` when no harmonic has a phase.
  double fundamental_turn_rad(bool& any) const {
    double num = 0.0, den = 0.0;
    any = false;
    for (int k = 1; k <= kMaxHarmonics; ++k) {
      if (!has_phase(k)) continue;
      const Sums& h = sums_[static_cast<std::size_t>(k - 1)];
      const double weight = k * k * h.power;
      num += weight * std::atan2(h.cross, h.dot) / k;
      den += weight;
      any = true;
    }
    return any ? num / den : 0.0;
  }

  /// 9: the phasor's amplitude at least 3 times its 1-sigma.
  static constexpr double kLockPower = 9.0;

 private:
  struct Sums {
    double cross = 0.0, dot = 0.0;       // [m^2/s^2]
    double power = 0.0, variance = 0.0;  // [m^2/s^2]
  };
  std::array<Sums, kMaxHarmonics> sums_{};
};

/// The tracker's state, carried through the filter's history with the axes' states.
struct RateState {
  double omega_rad_s = 0.0;    ///< [rad/s] w^
  double drift_rad_s2 = 0.0;   ///< [rad/s^2] r, the loop's integral: the rate's drift
  double bound_rad_s = 0.0;    ///< [rad/s] b, the bound on |w - w^|
};

/// The tracker's settings, in rad/s.
struct RateTrackerLimits {
  double min_rad_s = 0.0;
  double max_rad_s = 0.0;
  double lock_s = 1.0;       ///< [s] tau, the loop's time constant
  double frame_period_s = 0.01;  ///< [s] T, the tracker's nominal frame period
  double bound_decay = 1.0;       ///< [1] exp(-T / tau): the bound's shrinking per frame period T
};

inline RateTrackerLimits make_rate_limits(const EstimatorConfig& cfg) {
  const double two_pi = 2.0 * std::numbers::pi;
  return {two_pi * cfg.heart_rate_min_hz, two_pi * cfg.heart_rate_max_hz, cfg.heart_rate_lock_s,
          cfg.measurement_period_s(), std::exp(-cfg.measurement_period_s() / cfg.heart_rate_lock_s)};
}

/// At reset: w^ at the prior, b its reach to the farther end of the range.
inline RateState initial_rate(const RateTrackerLimits& lim, double prior_rad_s) {
  return {prior_rad_s, 0.0, std::max(lim.max_rad_s - prior_rad_s, prior_rad_s - lim.min_rad_s)};
}

/// The tracker after an update whose turns the detector summed; unchanged without a phase.
inline RateState track_rate(const RateTrackerLimits& lim, RateState r, const PhaseDetector& d) {
  bool any = false;
  const double turn = d.fundamental_turn_rad(any);
  if (!any) return r;
  r.omega_rad_s = std::clamp(r.omega_rad_s + 2.0 * turn / lim.lock_s + r.drift_rad_s2 * lim.frame_period_s,
                             lim.min_rad_s, lim.max_rad_s);
  r.drift_rad_s2 += turn / (lim.lock_s * lim.lock_s);
  r.bound_rad_s *= lim.bound_decay;
  return r;
}

/// True when the filter has locked to half the heart rate: its second harmonic, at 2 w^, carries more than
/// kOctavePower times the fundamental's power (the fundamental of a heartbeat carries the most), and the
/// doubled rate lies in the range. The filter then doubles w^ and makes its second harmonic the first.
inline bool locked_below_octave(const RateTrackerLimits& lim, const RateState& r, const PhaseDetector& d,
                                int harmonics) {
  constexpr double kOctavePower = 2.0;
  return harmonics >= 2 && d.has_phase(2) && d.power(2) > kOctavePower * d.power(1) &&
         2.0 * r.omega_rad_s <= lim.max_rad_s;
}

/// [rad^2/s] Phase diffusion of the fundamental for the filter's process noise: b^2 T.
inline double phase_diffusion_rad2_s(const RateTrackerLimits& lim, const RateState& r) {
  return r.bound_rad_s * r.bound_rad_s * lim.frame_period_s;
}

}  // namespace ema::control::estimation
