// Blood velocity profiles of the seed paper (eqs. 29, 30) and constant flow.
#pragma once

#include <cmath>
#include <numbers>

namespace ema::control {

enum class FlowKind {
  kConstant,    ///< v_f(t) = v0
  kPulsatile,   ///< eq. 29: v_f(t) = v0 (1 + 1.15 sin(2 pi t))
  kPulsatileHalved,  ///< eq. 30: eq. 29, halved for t >= halve_after_s
};

/// A blood velocity profile along the vessel axis.
struct FlowProfile {
  FlowKind kind = FlowKind::kConstant;
  double mean_mps = 0.035;          ///< [m/s] v0
  double pulse_amplitude = 1.15;    ///< [1] relative amplitude of the cardiac pulse
  double pulse_frequency_hz = 1.0;  ///< [Hz] heart rate
  double halve_after_s = 12.0;      ///< [s] eq. 30 only

  /// [m/s] Flow velocity at time t_s.
  double velocity_mps(double t_s) const {
    if (kind == FlowKind::kConstant) return mean_mps;
    double v = mean_mps *
               (1.0 + pulse_amplitude * std::sin(2.0 * std::numbers::pi * pulse_frequency_hz * t_s));
    if (kind == FlowKind::kPulsatileHalved && t_s >= halve_after_s) v *= 0.5;
    return v;
  }

  /// [m/s] Largest flow speed the profile reaches.
  double peak_mps() const {
    if (kind == FlowKind::kConstant) return std::abs(mean_mps);
    return std::abs(mean_mps) * (1.0 + std::abs(pulse_amplitude));
  }
};

}  // namespace ema::control
