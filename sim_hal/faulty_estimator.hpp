// Fault injection into the state estimate: a decorator of the estimator the loop runs that simulates a
// numeric blow-up. From non_finite_after_s on (the time of the last propagate()), up to non_finite_until_s
// (sim_hal/fault_window.hpp; inf: for ever), the velocity estimate is NaN while health() keeps reporting
// the wrapped estimator's figures, i.e. the estimator believes itself healthy: only the law's non-finite
// guard stands between the NaN and the coils. Otherwise transparent.
//
// Calling context: the methods below run on the loop's real-time thread, once per cycle unless their
// comment says otherwise, and never block or allocate; constructors and reset() run at start-up.
#pragma once

#include "control/state_estimator.hpp"
#include "sim_hal/fault_window.hpp"

#include <limits>

namespace ema::sim {

class FaultyEstimator final : public control::StateEstimator {
 public:
  /// inner is the estimator the wiring built; it must outlive this decorator.
  FaultyEstimator(control::StateEstimator& inner, double non_finite_after_s,
                  double non_finite_until_s = std::numeric_limits<double>::infinity())
      : inner_(inner), non_finite_after_s_(non_finite_after_s), non_finite_until_s_(non_finite_until_s) {}
  FaultyEstimator(const FaultyEstimator&) = delete;
  FaultyEstimator& operator=(const FaultyEstimator&) = delete;

  void reset(const control::PositionMeasurement& first) override { inner_.reset(first); }

  void propagate(std::int64_t now_ns, const control::AxisVector& applied_u_tpm) override {
    now_ns_ = now_ns;
    inner_.propagate(now_ns, applied_u_tpm);
  }

  control::MeasurementResult add_measurement(const control::PositionMeasurement& m) override {
    return inner_.add_measurement(m);
  }

  /// The wrapped estimate, with a NaN velocity once the fault is active.
  control::StateEstimate estimate() const override {
    control::StateEstimate e = inner_.estimate();
    if (fault_active(control::to_seconds(now_ns_), non_finite_after_s_, non_finite_until_s_))
      e.velocity_mps.setConstant(std::numeric_limits<double>::quiet_NaN());
    return e;
  }

  /// The wrapped estimator's health, unchanged: the blow-up is not reported.
  control::EstimatorHealth health() const override { return inner_.health(); }

 private:
  control::StateEstimator& inner_;
  double non_finite_after_s_;
  double non_finite_until_s_;
  std::int64_t now_ns_ = 0;  ///< [ns] time of the last propagate()
};

}  // namespace ema::sim
