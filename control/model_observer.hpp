// A first, simple model-based observer of velocity and flow from position alone.
//
// Between measurements it integrates the plant model with the applied gradient and the current flow
// estimate. On each measurement it corrects position, velocity and flow with fixed gains (an
// alpha-beta update whose velocity gain carries the correction, since the Stokes drag pulls the velocity
// to the flow within 1/|a1| = 6.5 ms). It ignores latency: the measurement is applied at the time it
// arrives. control/estimation/ holds the latency-compensating Kalman filter for precise work.
#pragma once

#include "control/plant.hpp"
#include "control/state_estimator.hpp"

namespace ema::control {

struct ModelObserverConfig {
  PlantCoefficients plant;
  int axes = 1;
  double position_gain = 0.5;       ///< [1] share of the innovation added to the position
  double velocity_gain = 0.1;       ///< [1] beta: velocity and flow change by beta * innovation / interval
  double starvation_s = 0.05;       ///< [s] no measurement for this long reports starvation
  bool estimate_flow = true;        ///< false pins the flow estimate at zero
};

class ModelObserver final : public StateEstimator {
 public:
  explicit ModelObserver(const ModelObserverConfig& c) : c_(c) {}

  void reset(const PositionMeasurement& first) override {
    est_ = StateEstimate{};
    est_.position_m = first.position_m;
    est_.valid = true;
    t_ns_ = first.timestamp_ns;
    last_meas_ns_ = first.timestamp_ns;
    health_ = EstimatorHealth{};
  }

  void propagate(std::int64_t now_ns, const AxisVector& applied_u_tpm) override {
    const double dt = to_seconds(now_ns - t_ns_);
    t_ns_ = now_ns;
    if (!(dt > 0.0)) return;
    // The model's drag couples the axes through |w| (control/plant.hpp): one step of the whole vector.
    const AxisVector& vf = est_.flow_mps;
    const PlantState s =
        rk4_step(c_.plant, PlantState{est_.position_m, est_.velocity_mps}, applied_u_tpm, vf, vf, vf, dt, c_.axes);
    est_.position_m = s.position_m;
    est_.velocity_mps = s.velocity_mps;
    health_.time_since_measurement_s = to_seconds(now_ns - last_meas_ns_);
    health_.starved = health_.time_since_measurement_s > c_.starvation_s;
  }

  MeasurementResult add_measurement(const PositionMeasurement& m) override {
    if (!m.position_m.allFinite()) {
      ++health_.rejected_other;
      return MeasurementResult::kRejectedNonFinite;
    }
    if (m.timestamp_ns > t_ns_) {
      ++health_.rejected_other;
      return MeasurementResult::kRejectedFromFuture;
    }
    const double dt_meas = to_seconds(m.timestamp_ns - last_meas_ns_);
    last_meas_ns_ = m.timestamp_ns;
    for (int k = 0; k < c_.axes; ++k) {
      const double r = m.position_m[k] - est_.position_m[k];
      est_.position_m[k] += c_.position_gain * r;
      if (c_.estimate_flow && dt_meas > 0.0) {
        const double dv = c_.velocity_gain * r / dt_meas;  // alpha-beta update of the drift speed
        est_.flow_mps[k] += dv;
        est_.velocity_mps[k] += dv;
      }
    }
    ++health_.accepted;
    health_.time_since_measurement_s = to_seconds(t_ns_ - last_meas_ns_);
    health_.starved = false;
    return MeasurementResult::kAccepted;
  }

  StateEstimate estimate() const override { return est_; }
  EstimatorHealth health() const override { return health_; }

 private:
  ModelObserverConfig c_;
  StateEstimate est_;
  EstimatorHealth health_;
  std::int64_t t_ns_ = 0;
  std::int64_t last_meas_ns_ = 0;
};

}  // namespace ema::control
