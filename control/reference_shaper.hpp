// Shapes operator input into a desired trajectory y_d that is C^2 and within speed and acceleration
// limits (seed paper Assumption 1, docs/physics.md section 4).
//
// The shaper is a critically damped second-order filter on a target velocity v_t:
//   y_d' = v,  v' = a,  a' = wn^2 (v_t - v) - 2 wn a.
// Its impulse response from v_t to v, h(t) = wn^2 t exp(-wn t), is non-negative with unit area, so
// |v(t)| <= sup |v_t| (for vectors too, by the triangle inequality), and |a(t)| <= sup|v_t| * int|h'| =
// sup|v_t| * 2 wn / e. Choosing wn = e a_max / (2 v_max) bounds |a| by a_max whatever the operator does.
// The filter is discretised exactly for a v_t held over each step, so the bounds hold at every sample.
// a is continuous (its derivative is bounded), so y_d is C^2.
//
// Calling context: the methods below run on the loop's real-time thread, once per cycle unless their
// comment says otherwise, and never block or allocate; constructors and reset() run at start-up.
#pragma once

#include "control/types.hpp"

namespace ema::control {

struct ShaperLimits {
  double max_speed_mps = 2e-3;    ///< [m/s] bound on |y_d'| (vector magnitude)
  double max_accel_mps2 = 2e-2;   ///< [m/s^2] bound on |y_d''| (vector magnitude)
};

class ReferenceShaper {
 public:
  /// limits must be positive (the configuration loader checks); dt_s is the loop period.
  ReferenceShaper(const ShaperLimits& limits, int axes, double dt_s);

  /// Starts at rest at position_m (bumpless: the reference begins where the robot is).
  void reset(const AxisVector& position_m);

  /// Rate mode: deflection (each entry in [-1, 1], magnitude clipped to 1) requests velocity
  /// deflection * max_speed; deadman released requests zero (the reference decelerates to a stop).
  const Reference& step_rate(const AxisVector& deflection, bool deadman);

  /// Waypoint mode: moves toward target_m at up to max_speed.
  const Reference& step_to(const AxisVector& target_m);

  const Reference& reference() const { return ref_; }
  double natural_frequency_rad_s() const { return wn_; }
  const ShaperLimits& limits() const { return limits_; }

 private:
  const Reference& advance(AxisVector target_velocity_mps);

  ShaperLimits limits_;
  int axes_;
  double dt_s_;
  double wn_;
  double waypoint_gain_per_s_;
  // Exact step of the critically damped filter, from closed-form solution (see .cpp).
  double e_decay_ = 0.0;
  Reference ref_;
};

}  // namespace ema::control
