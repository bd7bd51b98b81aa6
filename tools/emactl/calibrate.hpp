// emactl calibrate: the actuation matrix identified from the robot's motion in a still phantom (a
// designed sequence of current patterns, the tracker, the plant model), or from field-probe readings;
// both through fit_actuation(). Writes the [coils] TOML snippet only for a fit of full rank whose
// residual the noise explains.
#pragma once

#include "control/plant.hpp"
#include "tools/emactl/actuation_fit.hpp"
#include "tools/emactl/context.hpp"
#include "tools/emactl/energizer.hpp"

#include <Eigen/Dense>

#include <optional>
#include <string>

namespace ema::tools::emactl {

struct CalibrateOptions {
  std::optional<std::string> probe_csv;  ///< fit from field-probe readings instead of the motion
  double probe_sigma_tpm = 0.0;          ///< [T/m] 1-sigma of the probe's gradient readings
  std::optional<std::string> output;     ///< the TOML snippet's file (stdout otherwise, after the report)
  double tracker_sigma_m = 0.0;          ///< [m] 0: the configuration's estimator.measurement_sigma_m
  double hold_s = 0.5;                   ///< [s] per pattern, after settle_s
  double settle_s = 0.1;                 ///< [s]
  double gradient_share = 0.5;           ///< [1] of the gradient cap the patterns may reach (configured matrix)
  EnergizeLimits limits;
};

/// Sylvester-Hadamard patterns for coils coils (order the next power of two, first `coils` columns),
/// each as +h and -h in turn (the robot returns towards its start): 2 x order rows of +-1.
Eigen::MatrixXd excitation_patterns(int coils);

/// [T/m] gradient that holds velocity v_mps steady against the drag of the plant model (still fluid),
/// axis by axis as control/plant.hpp models it: a5 u_k = -(a1 + a2 |v_k| + a3 |v_k| / (1 + a4 sqrt|v_k|)) v_k.
Eigen::VectorXd gradient_for_velocity(const control::PlantCoefficients& p, const Eigen::VectorXd& v_mps);
/// [T/m per m/s] du/dv of the same relation at v_mps (positive: drag opposes motion).
double gradient_per_velocity(const control::PlantCoefficients& p, double v_mps);

int run_calibrate(const Context& ctx, const CalibrateOptions& o);

}  // namespace ema::tools::emactl
