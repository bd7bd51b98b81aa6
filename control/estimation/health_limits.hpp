// The estimator's health limits, derived from the tracker the configuration declares (rate, latency,
// noise) by one rule: the controller's configuration, its pre-flight, the comparison tool and
// docs/physics.md ("Estimator health limits") all use this, so no tool tunes them on its own.
//
// Start-up only: these functions allocate and may run the filter; never call them from the loop.
#pragma once

#include "control/estimation/estimator_config.hpp"

namespace ema::control::estimation {

/// Limits for a healthy tracker of cfg.measurement_rate_hz, cfg.max_latency_s and cfg.measurement_sigma_m.
struct HealthLimits {
  int history_capacity = 0;           ///< [loop cycles] the latency plus two frame periods, and a margin
  double starvation_s = 0.0;          ///< [s] three missing frame periods beyond the largest latency
  double max_position_sigma_m = 0.0;  ///< [m] divergence: above what the reset prior can reach
  /// [m] sigma_prior(T + L): how far the reset prior spreads before a healthy tracker's second frame; a
  /// divergence limit at or below it would call the filter diverged at once.
  double prior_spread_m = 0.0;
};

/// The rule (docs/physics.md, "Estimator health limits"):
/// - history_capacity = ceil((L + 2 T) f_loop) + 4 cycles (capped at kMaxHistory): a frame up to L old,
///   one period late, still finds its capture instant in the history;
/// - starvation_s = 3 T + L: the filter stamps an acceptance with the frame's capture time, so a frame of
///   latency L is already L old when it arrives; three frames missed beyond that are starvation;
/// - max_position_sigma_m = max(kDefaultMaxPositionSigmaM, 2 sigma_prior(T + L)): after a reset the
///   position 1-sigma grows from the prior (velocity and flow unknown) until the second frame, captured T
///   after the first, arrives L later; twice that peak is the margin for a second frame one more T + L late.
/// T = 1 / measurement_rate_hz, L = max_latency_s. cfg's other fields (priors, plant) are used as given.
HealthLimits derive_health_limits(const EstimatorConfig& cfg);

/// [m] The largest position 1-sigma (over the axes) of the filter configured by cfg, reset at rest with a
/// frame and propagated span_s with no further frame and no gradient: how far its prior alone spreads.
double prior_position_sigma_m(const EstimatorConfig& cfg, double span_s);

/// [1] Probability that one frame of a tracker whose noise is actual_sigma_m falls outside the gate the
/// filter sets for cfg.measurement_sigma_m (chi-square with cfg.axes degrees of freedom, the innovation
/// covariance taken as the measurement noise alone: an upper bound, as the state's own uncertainty only
/// widens the innovation covariance).
double outlier_probability(const EstimatorConfig& cfg, double actual_sigma_m);

/// [s] Expected time until cfg.max_consecutive_outliers frames in a row are gated for a tracker of
/// rate_hz with per-frame outlier probability p, which the filter declares divergence; +inf for p = 0.
double expected_time_to_false_divergence_s(const EstimatorConfig& cfg, double rate_hz, double p);

}  // namespace ema::control::estimation
