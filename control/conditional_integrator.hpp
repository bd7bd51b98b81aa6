// The integral of the tracking error with anti-windup driven by the saturation stage (STYLE.md habit 8):
// an axis the cap (or a current limit) clipped does not integrate in the clipped direction, nothing
// integrates on a non-finite request, and a non-finite error is always discarded.
//
// Calling context: the methods below run on the loop's real-time thread, once per cycle unless their
// comment says otherwise, and never block or allocate; constructors and reset() run at start-up.
#pragma once

#include "control/gradient_cap.hpp"
#include "control/types.hpp"

#include <cmath>

namespace ema::control {

class ConditionalIntegrator {
 public:
  ConditionalIntegrator(int axes, bool anti_windup) : axes_(axes), anti_windup_(anti_windup) {}

  void reset() { integral_m_s_.setZero(); }

  /// Adds error_m * dt_s per axis, as the cap allows. The integral must enter the request with a positive
  /// factor (Ki > 0), so error of the clipped sign would push the request further past the cap.
  void integrate(const AxisVector& error_m, const CapResult& cap, double dt_s) {
    for (int k = 0; k < axes_; ++k) {
      const double e = error_m[k];
      if (!std::isfinite(e)) continue;
      const int dir = cap.clipped_direction[k];
      if (anti_windup_ && ((dir > 0 && e > 0.0) || (dir < 0 && e < 0.0))) continue;
      if (anti_windup_ && cap.non_finite) continue;
      integral_m_s_[k] += e * dt_s;
    }
  }

  /// [m s] the integral of e per axis.
  const AxisVector& value() const { return integral_m_s_; }

 private:
  int axes_;
  bool anti_windup_;
  AxisVector integral_m_s_ = AxisVector::Zero();
};

}  // namespace ema::control
