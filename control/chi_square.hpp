// Points of the chi-square distribution, for consistency bands (NIS, NEES) and fit tests.
#pragma once

#include <cmath>

namespace ema::control {

/// The point of chi-square(dof) below which the share Phi(z) of it lies, z the standard normal quantile
/// (-1.96 and 1.96 for a two-sided 95 % band, 3.0902 for the upper 99.9 % point), by Wilson-Hilferty:
/// (x / k)^(1/3) is nearly normal with mean 1 - 2/(9k) and variance 2/(9k). Within 0.1 % of the exact
/// point for k > 100, about 1 % at k = 20.
inline double chi_square_quantile(double dof, double z) {
  const double c = 2.0 / (9.0 * dof);
  const double b = 1.0 - c + z * std::sqrt(c);
  return dof * b * b * b;
}

}  // namespace ema::control
