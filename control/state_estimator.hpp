// The interface every estimator of the microrobot's state implements.
//
// The loop never sees the true velocity or flow: it sees only timestamped position measurements and the
// gradient it applied. An estimator turns those into position, velocity and blood-flow estimates.
#pragma once

#include "control/types.hpp"

#include <cstdint>

namespace ema::control {

/// What the GLC consumes.
struct StateEstimate {
  AxisVector position_m = AxisVector::Zero();    ///< [m] x1^
  AxisVector velocity_mps = AxisVector::Zero();  ///< [m/s] x2^
  AxisVector flow_mps = AxisVector::Zero();      ///< [m/s] v_f^
  bool valid = false;  ///< false until the estimator has been reset from a measurement
};

/// Outcome of offering one measurement to an estimator.
enum class MeasurementResult {
  kAccepted,
  kRejectedTooOld,     ///< older than the estimator's stored history: not applied at the wrong time
  kRejectedFromFuture, ///< timestamp after the current time
  kRejectedNonFinite,  ///< NaN or infinite position
  kRejectedOutlier,    ///< innovation beyond the gate
};

/// Health figures the supervisor watches.
struct EstimatorHealth {
  double time_since_measurement_s = 0.0;  ///< [s] age of the newest accepted measurement
  bool starved = false;    ///< no accepted measurement for longer than the configured limit
  bool diverged = false;   ///< covariance or innovations out of bounds
  AxisVector position_sigma_m = AxisVector::Zero();  ///< [m] 1-sigma of the position estimate
  AxisVector velocity_sigma_mps = AxisVector::Zero();  ///< [m/s] 1-sigma of the velocity estimate
  AxisVector flow_sigma_mps = AxisVector::Zero();      ///< [m/s] 1-sigma of the flow estimate
  double nis = 0.0;  ///< normalised innovation squared of the last accepted measurement
  std::uint32_t accepted = 0;          ///< measurements applied
  std::uint32_t rejected_too_old = 0;  ///< measurements older than the history
  std::uint32_t rejected_other = 0;    ///< non-finite, future or outlier measurements
};

/// Estimator of position, velocity and flow per axis.
/// Calling order each cycle: propagate() to the cycle's time with the gradient applied since the previous
/// cycle, then add_measurement() for each measurement that arrived, then estimate().
/// All methods except reset() are called every cycle from the real-time thread; they must not block or
/// allocate.
class StateEstimator {
 public:
  virtual ~StateEstimator() = default;

  /// Starts the estimator at a measured position, at rest, with flow at its prior. Called at start and
  /// whenever the loop re-acquires the robot; not on the real-time path's steady state.
  virtual void reset(const PositionMeasurement& first) = 0;

  /// Advances to now_ns, the gradient applied_u_tpm having acted since the previous call.
  virtual void propagate(std::int64_t now_ns, const AxisVector& applied_u_tpm) = 0;

  /// Applies one measurement (its timestamp may lie in the past: latency).
  virtual MeasurementResult add_measurement(const PositionMeasurement& m) = 0;

  /// The estimate at the time of the last propagate().
  virtual StateEstimate estimate() const = 0;

  /// Health figures at the time of the last propagate().
  virtual EstimatorHealth health() const = 0;
};

}  // namespace ema::control
