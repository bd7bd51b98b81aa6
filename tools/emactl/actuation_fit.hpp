// The least-squares identification of the actuation matrix, shared by both inputs of emactl calibrate
// (the robot's motion in a still phantom, and field-probe readings): g_k = A i_k for every pattern k.
//
// Each axis row a_r of A is a weighted least-squares estimate from the K patterns: with I (K x coils) the
// currents, W = diag(1 / sigma_k^2) the weights of the gradient figures and g_r their column r,
// a_r = (I^T W I)^-1 I^T W g_r, whose covariance is (I^T W I)^-1 (the Gauss-Markov result
// sigma^2 (A^T A)^-1 with per-row sigmas). Pure; allocates (a tool, not the loop).
#pragma once

#include <Eigen/Dense>

#include <string>

namespace ema::tools::emactl {

/// What the fit is given.
struct FitInput {
  Eigen::MatrixXd currents_a;      ///< [A] K x coils, one row per pattern
  Eigen::MatrixXd gradient_tpm;    ///< [T/m] K x axes, the gradient each pattern made
  Eigen::VectorXd sigma_tpm;       ///< [T/m] K, 1-sigma noise of each row's gradient figures (per axis)
};

struct ActuationFit {
  bool solved = false;             ///< false: the patterns do not excite every coil (I^T W I singular)
  std::string error;               ///< why not solved
  Eigen::MatrixXd actuation_tpm_per_a;  ///< [T/m/A] axes x coils
  Eigen::MatrixXd sigma_tpm_per_a;      ///< [T/m/A] 1-sigma of each entry
  Eigen::MatrixXd residual_tpm;         ///< [T/m] K x axes, g - I A^T
  double chi2 = 0.0;               ///< sum of (residual / sigma)^2
  int dof = 0;                     ///< K axes - coils axes
  double chi2_limit = 0.0;         ///< the chi-square 99.9 % point for dof: above it the noise does not explain the residual
  double excitation_condition = 0.0;  ///< condition number of the patterns (I)
  Eigen::VectorXd singular_values;  ///< [T/m/A] of the identified matrix, descending
  double singular_threshold = 0.0;  ///< [T/m/A] a singular value below this is noise (rank)
  int rank = 0;
  double condition = 0.0;           ///< largest / smallest singular value of the identified matrix
  bool residual_explained() const { return chi2 <= chi2_limit; }
};

/// Fits A from the patterns. Rank: a singular value counts when it exceeds 3 x the largest perturbation
/// the fit's noise may cause, ||E||_2 <= sigma_max (sqrt(axes) + sqrt(coils)) for an axes x coils noise
/// matrix E of entries of 1-sigma at most sigma_max (the norm bound of Gaussian matrices).
ActuationFit fit_actuation(const FitInput& in);

/// Upper 99.9 % point of the chi-square distribution with dof degrees of freedom (Wilson-Hilferty).
double chi2_999(int dof);

}  // namespace ema::tools::emactl
