#include "tools/emactl/actuation_fit.hpp"

#include "control/chi_square.hpp"

#include <cmath>
#include <limits>

namespace ema::tools::emactl {

double chi2_999(int dof) { return control::chi_square_quantile(dof, 3.0902); }  // z(0.999) = 3.0902

ActuationFit fit_actuation(const FitInput& in) {
  ActuationFit f;
  const Eigen::Index k = in.currents_a.rows(), coils = in.currents_a.cols(), axes = in.gradient_tpm.cols();
  if (k < coils) {
    f.error = std::to_string(k) + " patterns for " + std::to_string(coils) + " coils: at least one per coil";
    return f;
  }
  const Eigen::VectorXd w = in.sigma_tpm.array().square().inverse();
  const Eigen::MatrixXd normal = in.currents_a.transpose() * w.asDiagonal() * in.currents_a;
  const Eigen::JacobiSVD<Eigen::MatrixXd> ex(in.currents_a);
  f.excitation_condition = ex.singularValues()(0) / ex.singularValues()(coils - 1);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(normal);
  if (ldlt.info() != Eigen::Success || !std::isfinite(f.excitation_condition) || f.excitation_condition > 1e8) {
    f.error = "the patterns do not excite every coil independently (condition " +
              std::to_string(f.excitation_condition) + ")";
    return f;
  }
  const Eigen::MatrixXd cov = ldlt.solve(Eigen::MatrixXd::Identity(coils, coils));
  const Eigen::MatrixXd at = ldlt.solve(in.currents_a.transpose() * w.asDiagonal() * in.gradient_tpm);  // coils x axes
  f.actuation_tpm_per_a = at.transpose();
  f.sigma_tpm_per_a = cov.diagonal().cwiseSqrt().transpose().replicate(axes, 1);
  f.residual_tpm = in.gradient_tpm - in.currents_a * at;
  f.chi2 = (f.residual_tpm.array().colwise() * w.array().sqrt()).square().sum();
  f.dof = static_cast<int>((k - coils) * axes);
  f.chi2_limit = f.dof > 0 ? chi2_999(f.dof) : 0.0;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(f.actuation_tpm_per_a);
  f.singular_values = svd.singularValues();
  const double sigma_max = f.sigma_tpm_per_a.maxCoeff();
  f.singular_threshold = 3.0 * sigma_max * (std::sqrt(static_cast<double>(axes)) + std::sqrt(static_cast<double>(coils)));
  for (Eigen::Index i = 0; i < f.singular_values.size(); ++i)
    if (f.singular_values(i) > f.singular_threshold) ++f.rank;
  const double smin = f.singular_values(f.singular_values.size() - 1);
  f.condition = smin > 0 ? f.singular_values(0) / smin : std::numeric_limits<double>::infinity();
  f.solved = true;
  return f;
}

}  // namespace ema::tools::emactl
