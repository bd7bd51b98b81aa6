// One axis of the plant-model extended Kalman filter: state, prediction and position update.
//
// State x = [p, v, m, h1, h2]: position [m], velocity [m/s], mean flow [m/s] and the two components of
// the cardiac harmonic [m/s]. The flow is v_f = m + h1; (h1, h2) rotates at the heart rate w:
//
//   dp/dt = v
//   dv/dt = drag(v - m - h1) + a5 u + n_a          (plant.hpp; n_a white, PSD accel_noise_psd)
//   dm/dt = n_m                                     (random walk, PSD flow_mean_noise_psd)
//   dh1/dt = w h2 + n_h,  dh2/dt = -w h1 + n_h      (harmonic, PSD flow_pulse_noise_psd each)
//
// Eq. 29, v_f = v0 (1 + 1.15 sin(2 pi t)), is exactly m = v0, h1 = 1.15 v0 sin(2 pi t): the periodic
// model holds it with no lag. States a flow model does not use are pinned to 0 with zero covariance.
#pragma once

#include "control/estimation/estimator_config.hpp"

#include <Eigen/Core>

namespace ema::control::estimation {

inline constexpr int kAxisStates = 5;
using AxisStateVector = Eigen::Matrix<double, kAxisStates, 1>;
using AxisCovariance = Eigen::Matrix<double, kAxisStates, kAxisStates>;

/// Indices into AxisStateVector.
enum AxisStateIndex : int { kPos = 0, kVel = 1, kMean = 2, kH1 = 3, kH2 = 4 };

/// Constants of the per-axis model, derived once from an EstimatorConfig.
struct AxisModel {
  PlantCoefficients plant;
  double omega_rad_s = 0.0;      ///< [rad/s] heart rate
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

/// Rotation of the harmonic over one step, shared by all axes of a step.
struct StepTrig {
  double dt_s = 0.0;
  double cos_half = 1.0, sin_half = 0.0;  ///< of w dt / 2
  double cos_full = 1.0, sin_full = 0.0;  ///< of w dt
};
StepTrig make_step_trig(const AxisModel& model, double dt_s);

/// Advances one axis by trig.dt_s (<= model.max_step_s) under gradient u held constant: RK4 on the
/// mean, a third-order discretisation of the Jacobian on the covariance. Allocation-free.
void predict_axis(const AxisModel& model, const StepTrig& trig, double u_tpm, AxisStateVector& x,
                  AxisCovariance& p);

/// Innovation of a position measurement z_m against the prior and its variance (with noise r_m2).
struct Innovation {
  double residual_m = 0.0;
  double variance_m2 = 0.0;
};
inline Innovation innovation(const AxisStateVector& x, const AxisCovariance& p, double z_m,
                             double r_m2) {
  return {z_m - x(kPos), p(kPos, kPos) + r_m2};
}

/// Kalman update of one axis with a position measurement (Joseph form, keeps P symmetric positive).
void update_axis(const AxisModel& model, double z_m, double r_m2, AxisStateVector& x,
                 AxisCovariance& p);

/// [m/s] The flow the state describes: m + h1.
inline double axis_flow(const AxisStateVector& x) { return x(kMean) + x(kH1); }

}  // namespace ema::control::estimation
