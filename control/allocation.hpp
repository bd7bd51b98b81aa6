// Gradient to coil currents through the calibrated actuation matrix (docs/physics.md section 5).
//
// Calling context: the methods below run on the loop's real-time thread, once per cycle unless their
// comment says otherwise, and never block or allocate; constructors and reset() run at start-up.
#pragma once

#include "control/types.hpp"

#include <optional>
#include <string>

namespace ema::control {

/// What allocation did in one cycle.
struct AllocationResult {
  CoilVector current_a;        ///< [A] setpoints, within every coil's limit
  double scale = 1.0;          ///< uniform factor applied to keep every coil within its limit (<= 1)
  bool limited = false;        ///< scale < 1
  AxisVector achieved_tpm = AxisVector::Zero();  ///< [T/m] A * current_a: the gradient the coils make
};

/// Minimum-norm current allocation i = A+ g with uniform scaling at the current limits.
class Allocator {
 public:
  /// Checks and prepares the allocation. A is axes x coils [T/m/A]; limits_a one positive limit per coil.
  /// Returns an error text naming the problem (rank, condition number, limit) or nothing on success.
  /// Start-up only: may allocate.
  static std::optional<std::string> validate(const ActuationMatrix& a, const CoilVector& limits_a,
                                             double max_condition);

  /// Builds the allocator; call validate() first (the constructor assumes a valid matrix).
  Allocator(const ActuationMatrix& a, const CoilVector& limits_a);

  /// Currents for a gradient request. If any coil would exceed its limit the whole vector is scaled down
  /// uniformly, which keeps the gradient's direction (clipping coils one by one would turn it).
  AllocationResult allocate(const AxisVector& gradient_tpm) const;

  int coils() const { return static_cast<int>(limits_a_.size()); }
  int axes() const { return static_cast<int>(a_.rows()); }
  const ActuationMatrix& actuation() const { return a_; }
  const AllocationMatrix& pseudo_inverse() const { return pinv_; }
  const CoilVector& current_limits() const { return limits_a_; }  ///< [A] per coil

 private:
  ActuationMatrix a_;
  AllocationMatrix pinv_;
  CoilVector limits_a_;
};

}  // namespace ema::control
