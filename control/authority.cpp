#include "control/authority.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ema::control {

double max_relative_speed_mps(const PlantCoefficients& c, double cap_tpm) {
  const double target = c.a5 * cap_tpm;  // drag magnitude to balance
  double lo = 0.0;
  double hi = 1.0;  // 1 m/s: far above any microrobot's reach for a positive drag
  while (-drag_accel(c, hi) < target && hi < 1e3) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-15; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (-drag_accel(c, mid) < target) lo = mid; else hi = mid;
  }
  return 0.5 * (lo + hi);
}

DirectionReach reachable_along(const Allocator& alloc, double cap_tpm, const AxisVector& direction) {
  // s_max(d) = min(cap, min_j L_j / |(A+ d)_j|) (derivation in authority.hpp).
  const CoilVector p = alloc.pseudo_inverse() * direction.head(alloc.axes());
  const CoilVector& limits = alloc.current_limits();
  double coils_tpm = std::numeric_limits<double>::infinity();
  for (int j = 0; j < p.size(); ++j) {
    const double mag = std::abs(p[j]);
    if (mag != 0.0) coils_tpm = std::min(coils_tpm, limits[j] / mag);  // p_j = 0: this coil sets no bound
  }
  DirectionReach r;
  r.gradient_tpm = std::min(cap_tpm, coils_tpm);
  if (coils_tpm < cap_tpm) {
    // Name the first coil at the minimum. Coils that tie by symmetry (an opposed pair) come out of the
    // SVD a few ulp apart, so a tie is judged to 1e-12: the name does not depend on rounding.
    for (int j = 0; j < p.size() && r.binding_coil < 0; ++j) {
      const double mag = std::abs(p[j]);
      if (mag != 0.0 && limits[j] / mag <= coils_tpm * (1.0 + 1e-12)) r.binding_coil = j;
    }
  }
  return r;
}

GradientReach reachable_gradient(const ActuationMatrix& a, const CoilVector& limits_a, double cap_tpm) {
  const Allocator alloc(a, limits_a);
  GradientReach g;
  g.axes = alloc.axes();
  g.worst.gradient_tpm = std::numeric_limits<double>::infinity();
  for (int k = 0; k < g.axes; ++k) {
    AxisVector e = AxisVector::Zero();
    e[k] = 1.0;
    g.axis[static_cast<std::size_t>(k)].positive = reachable_along(alloc, cap_tpm, e);
    g.axis[static_cast<std::size_t>(k)].negative = reachable_along(alloc, cap_tpm, -e);
    for (const int sign : {1, -1}) {
      const DirectionReach& r = sign > 0 ? g.axis[static_cast<std::size_t>(k)].positive
                                         : g.axis[static_cast<std::size_t>(k)].negative;
      if (r.gradient_tpm < g.worst.gradient_tpm) {
        g.worst = r;
        g.worst_axis = k;
        g.worst_sign = sign;
      }
    }
  }
  // Every unit direction: min(cap, min_j L_j / ||row j of A+||).
  g.any_direction_tpm = cap_tpm;
  const AllocationMatrix& pinv = alloc.pseudo_inverse();
  for (int j = 0; j < pinv.rows(); ++j) {
    const double n = pinv.row(j).norm();
    if (n > 0.0) g.any_direction_tpm = std::min(g.any_direction_tpm, limits_a[j] / n);
  }
  return g;
}

}  // namespace ema::control
