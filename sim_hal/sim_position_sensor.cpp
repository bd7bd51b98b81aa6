#include "sim_hal/sim_position_sensor.hpp"

#include "sim_hal/fault_window.hpp"

namespace ema::sim {

void SimPositionSensor::capture(std::int64_t t_ns, const control::AxisVector& true_position_m) {
  const double t_s = control::to_seconds(t_ns);
  if (fault_active(t_s, c_.stop_after_s, c_.stop_until_s)) return;
  const bool freeze = fault_active(t_s, c_.freeze_after_s, c_.freeze_until_s);
  if (freeze && !frozen_) frozen_position_m_ = true_position_m;
  frozen_ = freeze;
  control::PositionMeasurement m;
  m.timestamp_ns = t_ns;
  m.sequence = ++sequence_;
  const control::AxisVector& p = frozen_ ? frozen_position_m_ : true_position_m;
  for (int k = 0; k < c_.axes; ++k) {
    const double n = c_.noise_sigma_m > 0.0 ? c_.noise_sigma_m * noise_(rng_) : 0.0;
    m.position_m[k] = p[k] + (frozen_ ? 0.0 : n);
  }
  // A tracker whose image processing has failed: the frame still arrives on time, its position is NaN.
  if (fault_active(t_s, c_.non_finite_after_s, c_.non_finite_until_s))
    for (int k = 0; k < c_.axes; ++k) m.position_m[k] = std::numeric_limits<double>::quiet_NaN();
  if (tail_ - head_ == kCapacity) ++head_;  // overwrite the oldest undelivered frame
  ring_[tail_ % kCapacity] = {t_ns + static_cast<std::int64_t>(c_.latency_s * control::kNsPerS + 0.5), m};
  ++tail_;
}

std::optional<control::PositionMeasurement> SimPositionSensor::poll() {
  std::optional<control::PositionMeasurement> newest;
  while (head_ != tail_ && ring_[head_ % kCapacity].arrival_ns <= now_ns_) {
    newest = ring_[head_ % kCapacity].m;
    ++head_;
  }
  if (newest) ++stats_.received;
  return newest;
}

}  // namespace ema::sim
