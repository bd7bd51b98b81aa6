// Configuration of the plant-model extended Kalman filter (ekf_state_estimator.hpp).
//
// Plain values, checked once at start-up by validate(); the real-time path never re-checks them.
#pragma once

#include "control/plant.hpp"

#include <optional>
#include <string>

namespace ema::control::estimation {

/// Largest number of loop cycles the latency history can hold (128 ms at 1 kHz).
inline constexpr int kMaxHistory = 128;

/// Largest number of harmonics of the heart rate the periodic flow model carries.
inline constexpr int kMaxHarmonics = 2;

/// Defaults of the filter's tuning, shared with the configuration's settings table.
inline constexpr double kDefaultAccelNoisePsd = 1e-6;      ///< [m^2/s^3]
inline constexpr double kDefaultFlowNoisePsd = 2e-8;       ///< [m^2/s^3] mean flow and each harmonic
inline constexpr double kDefaultMaxPositionSigmaM = 1e-3;  ///< [m]

/// How the filter models the blood velocity along each axis.
enum class FlowModel {
  kZero,        ///< flow pinned to 0 (the estimator of the seed paper's setting, for comparison)
  kRandomWalk,  ///< flow = m, m a random walk
  kPeriodic,    ///< flow = m + c1 (+ c2), m a random walk, (ck, sk) the k-th cardiac harmonic at k times the heart rate
};

/// What validate() found wrong: the field, its value and the range it must lie in.
struct ConfigError {
  const char* field = "";
  double value = 0.0;
  double min = 0.0;
  double max = 0.0;

  /// "EstimatorConfig.<field> = <value> is outside [<min>, <max>]". Start-up only: allocates.
  std::string message() const;
};

/// Settings of the estimator. Units are SI; noise densities are one-sided power spectral densities.
struct EstimatorConfig {
  int axes = 3;                      ///< [1] axes estimated (1..kMaxAxes)
  double loop_rate_hz = 1000.0;      ///< [Hz] rate of propagate(); also the largest integration step
  double measurement_rate_hz = 100.0;  ///< [Hz] nominal tracker frame rate (20..200 Hz supported)
  double measurement_sigma_m = 10e-6;  ///< [m] 1-sigma position noise of the tracker, per axis
  double max_latency_s = 0.030;      ///< [s] largest expected measurement latency
  int history_capacity = 64;         ///< [cycles] latency history; must cover max_latency_s + 1 cycle

  FlowModel flow_model = FlowModel::kPeriodic;
  /// The vessel axis: blood flows along it only, so the other axes carry no flow states. -1: every axis
  /// has the flow model (a vessel not aligned with an axis).
  int flow_axis = -1;
  /// [Hz] the prior of the heart rate: the periodic flow model starts at it and tracks the rate online
  /// within [heart_rate_min_hz, heart_rate_max_hz] (rate_tracker.hpp); min = max fixes it.
  double heart_rate_hz = 1.0;
  double heart_rate_min_hz = 0.8;    ///< [Hz] lowest heart rate the tracker may reach
  double heart_rate_max_hz = 2.0;    ///< [Hz] highest heart rate the tracker may reach
  double heart_rate_lock_s = 1.0;    ///< [s] time constant of the rate tracker's first-order loop
  int harmonics = 1;                 ///< [1] harmonics of the heart rate modelled (1..kMaxHarmonics)

  double accel_noise_psd = kDefaultAccelNoisePsd;       ///< [m^2/s^3] white acceleration: drag and gain model error
  double flow_mean_noise_psd = kDefaultFlowNoisePsd;   ///< [m^2/s^3] random walk of the mean flow m
  double flow_pulse_noise_psd = kDefaultFlowNoisePsd;  ///< [m^2/s^3] random walk of each harmonic component h1, h2

  double velocity_prior_sigma_mps = 0.02;  ///< [m/s] 1-sigma of the velocity at reset (mean 0: at rest)
  double flow_prior_mps = 0.0;             ///< [m/s] mean flow assumed at reset
  double flow_prior_sigma_mps = 0.02;      ///< [m/s] 1-sigma of the mean flow at reset
  double pulse_prior_sigma_mps = 0.02;     ///< [m/s] 1-sigma of each harmonic component at reset

  double starvation_periods = 3.0;  ///< [measurement periods] no accepted measurement this long: starved
  double gate_nis = 0.0;  ///< [1] innovation gate on the NIS; 0 selects the 99.9 % chi-square point
  int max_consecutive_outliers = 5;    ///< [1] this many gated measurements in a row: diverged
  double max_position_sigma_m = kDefaultMaxPositionSigmaM;  ///< [m] position 1-sigma beyond this: diverged

  PlantCoefficients plant = coefficients(PhysicalParams{});  ///< a1..a5 of the plant model

  /// The first field out of its range, or nullopt when the configuration is usable.
  std::optional<ConfigError> validate() const;

  /// [s] nominal tracker frame period.
  double measurement_period_s() const { return 1.0 / measurement_rate_hz; }
  /// [1] the innovation gate actually used: gate_nis, or the 99.9 % point of chi-square(axes).
  double effective_gate_nis() const;
};

}  // namespace ema::control::estimation
