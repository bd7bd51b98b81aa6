#include "control/allocation.hpp"

#include <Eigen/SVD>

#include <cmath>
#include <cstdio>

namespace ema::control {

std::optional<std::string> Allocator::validate(const ActuationMatrix& a, const CoilVector& limits_a,
                                               double max_condition) {
  char buf[256];
  if (a.rows() < 1 || a.rows() > kMaxAxes || a.cols() < 1 || a.cols() > kMaxCoils) {
    std::snprintf(buf, sizeof buf, "actuation matrix is %dx%d; allowed 1..%d axes by 1..%d coils",
                  static_cast<int>(a.rows()), static_cast<int>(a.cols()), kMaxAxes, kMaxCoils);
    return std::string(buf);
  }
  if (!a.allFinite()) return std::string("actuation matrix has a non-finite entry");
  if (limits_a.size() != a.cols()) {
    std::snprintf(buf, sizeof buf, "%d current limits given for %d coils",
                  static_cast<int>(limits_a.size()), static_cast<int>(a.cols()));
    return std::string(buf);
  }
  for (int i = 0; i < limits_a.size(); ++i) {
    if (!(limits_a[i] > 0.0) || !std::isfinite(limits_a[i])) {
      std::snprintf(buf, sizeof buf, "current limit of coil %d is %g A; allowed (0, inf)", i, limits_a[i]);
      return std::string(buf);
    }
  }
  const Eigen::MatrixXd dense = a;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(dense);
  const Eigen::VectorXd& s = svd.singularValues();
  const double smax = s.maxCoeff();
  const double smin = s.minCoeff();
  if (a.rows() > a.cols() || !(smin > smax * 1e-12)) {
    std::snprintf(buf, sizeof buf,
                  "actuation matrix has rank below its %d axes (singular values %g .. %g T/m/A): some "
                  "gradient direction cannot be produced",
                  static_cast<int>(a.rows()), smax, smin);
    return std::string(buf);
  }
  const double cond = smax / smin;
  if (cond > max_condition) {
    std::snprintf(buf, sizeof buf, "actuation matrix condition number %.4g exceeds the allowed %.4g",
                  cond, max_condition);
    return std::string(buf);
  }
  return std::nullopt;
}

Allocator::Allocator(const ActuationMatrix& a, const CoilVector& limits_a) : a_(a), limits_a_(limits_a) {
  // Full row rank (checked in validate): A+ = A^T (A A^T)^-1 through the SVD, computed once here.
  const Eigen::MatrixXd dense = a;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(dense, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd s = svd.singularValues();
  const Eigen::MatrixXd pinv =
      svd.matrixV() * s.cwiseInverse().asDiagonal() * svd.matrixU().transpose();
  pinv_ = pinv;
}

AllocationResult Allocator::allocate(const AxisVector& gradient_tpm) const {
  AllocationResult r;
  r.current_a.noalias() = pinv_ * gradient_tpm.head(a_.rows());
  double scale = 1.0;
  for (int i = 0; i < r.current_a.size(); ++i) {
    const double mag = std::abs(r.current_a[i]);
    if (mag > limits_a_[i]) scale = std::min(scale, limits_a_[i] / mag);  // always < 1 here
  }
  if (!r.current_a.allFinite()) {
    r.current_a.setZero();
    scale = 0.0;
  }
  if (scale < 1.0) {
    r.current_a *= scale;
    r.limited = true;
  }
  r.scale = scale;
  r.achieved_tpm.head(a_.rows()).noalias() = a_ * r.current_a;
  return r;
}

}  // namespace ema::control
