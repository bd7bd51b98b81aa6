// Fault detection of the control loop: each cycle's inputs reduced to the supervisor's fault bits
// (firmware/supervisor.hpp). Pure logic: no I/O, no allocation.
//
// Every method is called from the real-time thread, once per cycle or per measurement; none blocks or
// allocates.
#pragma once

#include "control/state_estimator.hpp"
#include "control/types.hpp"
#include "firmware/supervisor.hpp"
#include "hal/coil_bus.hpp"

#include <cstdint>

namespace ema::firmware {

struct FaultDetectorConfig {
  int axes = 1;
  std::int64_t period_ns = 1'000'000;              ///< [ns] loop period (drains the E2E bucket)
  std::int64_t position_timeout_ns = 50'000'000;   ///< [ns] no new measurement for this long: stale
  control::AxisVector workspace_min_m = control::AxisVector::Constant(-0.05);
  control::AxisVector workspace_max_m = control::AxisVector::Constant(0.05);
  double e2e_fault_count = 10.0;                   ///< rejections within e2e_window_ns that make a fault
  std::int64_t e2e_window_ns = 1'000'000'000;       ///< [ns] window of the E2E leaky bucket
  /// Measurements in a row that repeat the one before exactly, on every axis, that make the stream frozen
  /// (0: never). A tracker's noise makes two frames' doubles equal with a probability of the order of its
  /// resolution over its noise per axis: ten in a row do not happen while it images (README.md, Faults).
  int position_frozen_frames = 10;
};

/// What else the loop saw this cycle besides the drivers.
struct CycleEvents {
  bool closed_loop = false;          ///< the previous cycle ran the law (tracking or hold)
  bool estimator_unhealthy = false;  ///< starved or diverged (and such faults are enabled)
  bool overrun = false;              ///< the runner reported its consecutive-overrun limit
  bool non_finite_output = false;    ///< the law's output was non-finite in the previous cycle
};

class FaultDetector {
 public:
  explicit FaultDetector(const FaultDetectorConfig& cfg) : cfg_(cfg) {}

  /// Notes a measurement that arrived at now_ns: whether it is finite and inside the workspace box. A
  /// non-finite coordinate is its own fault, not also "outside".
  void on_measurement(std::int64_t now_ns, const control::PositionMeasurement& m);

  /// The newest measurement is finite and inside the workspace.
  bool position_acceptable() const { return last_finite_ && last_inside_; }
  /// A measurement arrived within the position timeout and it is acceptable.
  bool position_valid(std::int64_t now_ns) const {
    return now_ns - last_arrival_ns_ <= cfg_.position_timeout_ns && position_acceptable();
  }

  /// The figures behind the bits, for the event log: the newest measurement's arrival and position, and the
  /// E2E bucket's level after the last detect().
  std::int64_t last_arrival_ns() const { return last_arrival_ns_; }
  const control::AxisVector& last_position_m() const { return last_position_m_; }
  /// Measurements in a row, up to the newest, that repeated the one before exactly.
  int repeated_frames() const { return repeated_; }
  double e2e_level() const { return e2e_bucket_; }
  const FaultDetectorConfig& config() const { return cfg_; }

  /// This cycle's fault bits, given the drivers' report, the supervisor's state before this cycle and the
  /// loop's events. Feeds the E2E leaky bucket, so call it exactly once per cycle.
  std::uint32_t detect(std::int64_t now_ns, const hal::DriverReport& drivers, SupervisorState state,
                       const CycleEvents& events);

 private:
  std::uint32_t driver_faults(const hal::DriverReport& drivers, SupervisorState state) const;
  std::uint32_t e2e_fault(std::uint64_t rejected_total);

  FaultDetectorConfig cfg_;
  std::int64_t last_arrival_ns_ = 0;
  control::AxisVector last_position_m_ = control::AxisVector::Zero();
  bool last_finite_ = true;
  bool last_inside_ = true;
  int repeated_ = 0;  ///< measurements in a row equal to the one before on every axis (finite ones only)
  bool measured_ = false;  ///< a measurement arrived (the first has no one before it)
  std::uint64_t last_e2e_rejected_ = 0;
  std::uint64_t foreign_sender_seen_ = 0;  ///< DriverReport::foreign_sender already reported
  double e2e_bucket_ = 0.0;  ///< leaky bucket of end-to-end rejections
};

}  // namespace ema::firmware
