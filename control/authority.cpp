#include "control/authority.hpp"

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

}  // namespace ema::control
