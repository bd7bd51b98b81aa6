// TRUTH estimator: reads the simulated plant's true state. For tests of the control law itself only;
// it cannot exist on the board. The flow it reports is either the true flow or zero (flow unknown).
#pragma once

#include "control/state_estimator.hpp"
#include "sim_hal/sim_plant.hpp"

namespace ema::sim {

class TruthEstimator final : public control::StateEstimator {
 public:
  TruthEstimator(const SimPlant& plant, bool flow_known) : plant_(plant), flow_known_(flow_known) {}

  void reset(const control::PositionMeasurement&) override { valid_ = true; }
  void propagate(std::int64_t, const control::AxisVector&) override {}
  control::MeasurementResult add_measurement(const control::PositionMeasurement&) override {
    return control::MeasurementResult::kAccepted;
  }
  control::StateEstimate estimate() const override {
    control::StateEstimate e;
    e.position_m = plant_.position_m();
    e.velocity_mps = plant_.velocity_mps();
    e.flow_mps = flow_known_ ? plant_.flow_mps() : control::AxisVector::Zero();
    e.valid = valid_;
    return e;
  }
  control::EstimatorHealth health() const override { return {}; }

 private:
  const SimPlant& plant_;
  bool flow_known_;
  bool valid_ = false;
};

}  // namespace ema::sim
