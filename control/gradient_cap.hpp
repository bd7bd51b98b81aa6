// The hard cap on the magnetic field gradient.
//
// Calling context: the methods below run on the loop's real-time thread, once per cycle unless their
// comment says otherwise, and never block or allocate; constructors and reset() run at start-up.
#pragma once

#include "control/types.hpp"

#include <cmath>

namespace ema::control {

/// [T/m] The hard cap of the product. Configuration may lower it, never raise it.
inline constexpr double kGradientCapLimitTpm = 1e-2;

/// What the cap did to one request.
struct CapResult {
  AxisVector applied_tpm = AxisVector::Zero();  ///< [T/m] the gradient that goes out
  bool saturated = false;   ///< the request was reduced
  bool non_finite = false;  ///< the request had a NaN or infinite entry; zero goes out
  /// Per axis: +1 if that axis was reduced while positive, -1 while negative, 0 if untouched.
  /// The integrator reads this to refuse to grow in the direction that was clipped.
  Eigen::Matrix<int, kMaxAxes, 1> clipped_direction = Eigen::Matrix<int, kMaxAxes, 1>::Zero();
};

/// Limits the magnitude of the gradient vector and keeps its direction.
class GradientCap {
 public:
  /// cap_tpm must lie in (0, kGradientCapLimitTpm]; the configuration loader refuses anything else.
  explicit GradientCap(double cap_tpm) : cap_tpm_(cap_tpm) {}

  double cap_tpm() const { return cap_tpm_; }

  CapResult apply(const AxisVector& request_tpm) const {
    CapResult r;
    if (!request_tpm.allFinite()) {
      r.non_finite = true;
      r.saturated = true;
      return r;  // applied stays zero
    }
    const double norm = request_tpm.norm();
    if (norm <= cap_tpm_) {
      r.applied_tpm = request_tpm;
      return r;
    }
    // Scale factor strictly below 1: the cap only ever reduces a request.
    r.applied_tpm = request_tpm * (cap_tpm_ / norm);
    r.saturated = true;
    for (int k = 0; k < kMaxAxes; ++k) {
      if (request_tpm[k] > 0.0) r.clipped_direction[k] = 1;
      if (request_tpm[k] < 0.0) r.clipped_direction[k] = -1;
    }
    return r;
  }

 private:
  double cap_tpm_;
};

}  // namespace ema::control
