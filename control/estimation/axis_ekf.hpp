// One axis of the plant-model extended Kalman filter: state, prediction and position update.
//
// State x = [p, v, m, c1, s1, c2, s2]: position [m], velocity [m/s], mean flow [m/s] and, for each
// harmonic k = 1..harmonics of the heart rate w, the two components (ck, sk) of its phasor [m/s]. The
// flow is v_f = m + c1 + c2; (ck, sk) rotates at k w:
//
//   dp/dt = v
//   dv/dt = drag(v - v_f) + a5 u + n_a              (plant.hpp; n_a white, PSD accel_noise_psd)
//   dm/dt = n_m                                      (random walk, PSD flow_mean_noise_psd)
//   dck/dt = k w sk + n_h,  dsk/dt = -k w ck + n_h   (harmonic k, PSD flow_pulse_noise_psd each)
//
// Eq. 29, v_f = v0 (1 + 1.15 sin(2 pi t)), is exactly m = v0, c1 = 1.15 v0 sin(2 pi t) with one
// harmonic: the periodic model holds it with no lag. The heart rate w is not a state of this filter: it
// is the shared estimate of the rate tracker (rate_tracker.hpp), passed in. States a flow model does not
// use (the flow states of a model without flow, harmonics beyond those configured) are pinned to 0 with
// zero covariance.
#pragma once

#include "control/estimation/estimator_config.hpp"

#include <Eigen/Core>

#include <array>

namespace ema::control::estimation {

inline constexpr int kAxisStates = 3 + 2 * kMaxHarmonics;
using AxisStateVector = Eigen::Matrix<double, kAxisStates, 1>;
using AxisCovariance = Eigen::Matrix<double, kAxisStates, kAxisStates>;

/// Indices into AxisStateVector; harmonic k (1-based) is at kH1 + 2 (k - 1), kH2 + 2 (k - 1).
enum AxisStateIndex : int { kPos = 0, kVel = 1, kMean = 2, kH1 = 3, kH2 = 4 };
/// Index of the first (cosine-like, part of the flow) component of harmonic k = 1..kMaxHarmonics.
constexpr int harmonic_index(int k) { return kH1 + 2 * (k - 1); }

/// Constants of the per-axis model, derived once from an EstimatorConfig.
struct AxisModel {
  PlantCoefficients plant;
  int harmonics = 0;             ///< [1] harmonics modelled on this axis (0 without the periodic model)
  int states = kAxisStates;      ///< [1] the states used: a prefix of the state vector (2, 3, 5 or 7)
  double q_accel = 0.0;          ///< [m^2/s^3]
  double q_mean = 0.0;           ///< [m^2/s^3]
  double q_pulse = 0.0;          ///< [m^2/s^3]
  double max_step_s = 1e-3;      ///< [s] longest single integration step
  AxisStateVector active = AxisStateVector::Ones();  ///< 1 for states the flow model uses, else 0
};

/// Builds the model constants; cfg must have passed validate().
/// The model of one axis: the configured flow model on the vessel axis (or every axis when
/// cfg.flow_axis < 0), no flow states elsewhere.
AxisModel make_axis_model(const EstimatorConfig& cfg, int axis);

/// Mean and covariance of one axis at reset: measured position, at rest, flow at its prior.
void initial_axis(const EstimatorConfig& cfg, const AxisModel& model, double position_m,
                  AxisStateVector& x, AxisCovariance& p);

/// Rotation of each harmonic over one step at heart rate omega_rad_s, shared by all axes of a step.
struct StepTrig {
  double dt_s = 0.0;
  double omega_rad_s = 0.0;                ///< [rad/s] the fundamental's rate over the step
  double phase_diffusion_rad2_s = 0.0;     ///< [rad^2/s] of the fundamental, from the rate's uncertainty
  std::array<double, kMaxHarmonics> cos_half{}, sin_half{};  ///< of k w dt / 2, harmonic k at [k - 1]
  std::array<double, kMaxHarmonics> cos_full{}, sin_full{};  ///< of k w dt
};
StepTrig make_step_trig(double omega_rad_s, double dt_s);

/// Advances axes 0..axes-1 by trig.dt_s (<= max_step_s) under gradients u_tpm held constant: on each,
/// RK4 on the plant with the harmonics rotated exactly, a third-order discretisation of the Jacobian on
/// the covariance. The drag is the vector plant's (vector_drag.hpp), axis a's others' squared relative
/// speed others_m2s2[a] held over the step. The axes' RK4 steps run side by side (independent, each the
/// same operations as plant.hpp's rk4_axis_step on that axis alone). Allocation-free.
void predict_axes(const std::array<AxisModel, kMaxAxes>& models, int axes, const StepTrig& trig,
                  const AxisVector& u_tpm, const std::array<double, kMaxAxes>& others_m2s2,
                  std::array<AxisStateVector, kMaxAxes>& x, std::array<AxisCovariance, kMaxAxes>& p);

/// Innovation of a position measurement z_m against the prior and its variance (with noise r_m2).
struct Innovation {
  double residual_m = 0.0;
  double variance_m2 = 0.0;
};
inline Innovation innovation(const AxisStateVector& x, const AxisCovariance& p, double z_m,
                             double r_m2) {
  return {z_m - x(kPos), p(kPos, kPos) + r_m2};
}

/// Kalman update of one axis with a position measurement: the Joseph form, written out for the scalar
/// measurement (axis_ekf.cpp), keeps P exactly symmetric and, as the product form did, positive
/// semi-definite.
void update_axis(const AxisModel& model, double z_m, double r_m2, AxisStateVector& x,
                 AxisCovariance& p);

/// After the heart rate doubled (rate_tracker.hpp, locked_below_octave): the second harmonic becomes the
/// fundamental, with its covariance, and the new second harmonic starts at 0 with variance pulse_var_m2s2.
void promote_second_harmonic(double pulse_var_m2s2, AxisStateVector& x, AxisCovariance& p);

/// [m/s] The flow the state describes: m plus the first component of each harmonic.
inline double axis_flow(const AxisStateVector& x) {
  double f = x(kMean);
  for (int k = 1; k <= kMaxHarmonics; ++k) f += x(harmonic_index(k));
  return f;
}

/// [m^2/s^2] Variance of axis_flow(x) under covariance p.
double axis_flow_variance(const AxisCovariance& p);

}  // namespace ema::control::estimation
