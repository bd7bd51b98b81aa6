#include "control/reference_shaper.hpp"

#include <cmath>
#include <numbers>

namespace ema::control {

ReferenceShaper::ReferenceShaper(const ShaperLimits& limits, int axes, double dt_s)
    : limits_(limits), axes_(axes), dt_s_(dt_s) {
  // wn = e a_max / (2 v_max) bounds |a| by a_max (header comment).
  wn_ = std::numbers::e * limits_.max_accel_mps2 / (2.0 * limits_.max_speed_mps);
  e_decay_ = std::exp(-wn_ * dt_s_);
  // Waypoint mode closes a position loop v_t = k (target - y_d) around the filter; with k = wn / 6 the
  // loop s (s + wn)^2 + k wn^2 is well damped (Routh: 2 wn * wn^2 > k wn^2).
  waypoint_gain_per_s_ = wn_ / 6.0;
}

void ReferenceShaper::reset(const AxisVector& position_m) {
  ref_ = Reference{};
  for (int k = 0; k < axes_; ++k) ref_.position_m[k] = position_m[k];
}

const Reference& ReferenceShaper::step_rate(const AxisVector& deflection, bool deadman) {
  AxisVector d = AxisVector::Zero();
  if (deadman && deflection.allFinite()) {
    for (int k = 0; k < axes_; ++k) d[k] = deflection[k];
    const double n = d.norm();
    if (n > 1.0) d /= n;  // full deflection means full speed, never more
  }
  return advance(d * limits_.max_speed_mps);
}

const Reference& ReferenceShaper::step_to(const AxisVector& target_m) {
  AxisVector vt = AxisVector::Zero();
  if (target_m.allFinite()) {
    for (int k = 0; k < axes_; ++k) vt[k] = waypoint_gain_per_s_ * (target_m[k] - ref_.position_m[k]);
    const double n = vt.norm();
    if (n > limits_.max_speed_mps) vt *= limits_.max_speed_mps / n;
  }
  return advance(vt);
}

const Reference& ReferenceShaper::advance(AxisVector vt) {
  // Closed-form solution over one step with v_t held: with e = v - v_t,
  //   e(t) = (c1 + c2 t) exp(-wn t), c1 = e0, c2 = a0 + wn e0,  a = e',
  //   y_d(T) = y_d(0) + v_t T + c1 (1 - E) / wn + c2 ((1 - E) / wn^2 - T E / wn),  E = exp(-wn T).
  const double T = dt_s_;
  const double E = e_decay_;
  const double wn = wn_;
  for (int k = 0; k < axes_; ++k) {
    const double c1 = ref_.velocity_mps[k] - vt[k];
    const double c2 = ref_.accel_mps2[k] + wn * c1;
    ref_.position_m[k] += vt[k] * T + c1 * (1.0 - E) / wn + c2 * ((1.0 - E) / (wn * wn) - T * E / wn);
    ref_.velocity_mps[k] = vt[k] + (c1 + c2 * T) * E;
    ref_.accel_mps2[k] = (c2 - wn * (c1 + c2 * T)) * E;
  }
  return ref_;
}

}  // namespace ema::control
