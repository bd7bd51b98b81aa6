// The imaging/tracking computer in simulation: samples the true position at its frame rate, adds seeded
// Gaussian noise, and delivers each measurement after its latency. Faults: stop (stale stream), freeze
// (same position, fresh timestamps) and non-finite (NaN positions, fresh timestamps), each over a window
// [*_after_s, *_until_s) of the frames' capture times (sim_hal/fault_window.hpp); until inf: for ever.
#pragma once

#include "control/types.hpp"
#include "hal/position_source.hpp"

#include <array>
#include <cstdint>
#include <limits>
#include <random>

namespace ema::sim {

struct SimSensorConfig {
  int axes = 1;
  double rate_hz = 100.0;        ///< [Hz] frame rate
  double latency_s = 0.0;        ///< [s] from image to arrival at the controller
  double noise_sigma_m = 0.0;    ///< [m] 1-sigma per axis
  std::uint64_t seed = 1;
  double stop_after_s = std::numeric_limits<double>::infinity();    ///< fault: no frames after this
  double stop_until_s = std::numeric_limits<double>::infinity();    ///< ... until this
  double freeze_after_s = std::numeric_limits<double>::infinity();  ///< fault: position frozen after this
  double freeze_until_s = std::numeric_limits<double>::infinity();  ///< ... until this
  double non_finite_after_s = std::numeric_limits<double>::infinity();  ///< fault: frames imaged from then on are NaN
  double non_finite_until_s = std::numeric_limits<double>::infinity();  ///< ... until this
};

class SimPositionSensor final : public hal::PositionSource {
 public:
  explicit SimPositionSensor(const SimSensorConfig& c) : c_(c), rng_(c.seed) {}

  /// [ns] Period between frames.
  std::int64_t period_ns() const {
    return static_cast<std::int64_t>(control::kNsPerS / c_.rate_hz + 0.5);
  }

  /// Takes a frame of true_position_m at t_ns (the simulation calls this at each frame instant).
  void capture(std::int64_t t_ns, const control::AxisVector& true_position_m);

  /// Lets poll() see the frames that have arrived by now_ns.
  void set_now(std::int64_t now_ns) { now_ns_ = now_ns; }

  std::optional<control::PositionMeasurement> poll() override;
  hal::PositionSourceStats stats() const override { return stats_; }

 private:
  struct Pending {
    std::int64_t arrival_ns;
    control::PositionMeasurement m;
  };
  static constexpr std::size_t kCapacity = 256;  // frames in flight: 30 ms at 200 Hz is 6

  SimSensorConfig c_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
  std::array<Pending, kCapacity> ring_{};
  std::size_t head_ = 0;  // next to deliver
  std::size_t tail_ = 0;  // next free
  std::uint32_t sequence_ = 0;
  std::int64_t now_ns_ = 0;
  bool frozen_ = false;
  control::AxisVector frozen_position_m_ = control::AxisVector::Zero();
  hal::PositionSourceStats stats_;
};

}  // namespace ema::sim
