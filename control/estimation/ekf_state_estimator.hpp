// Latency-compensated extended Kalman filter of position, velocity and blood flow, per axis, on the
// plant model of plant.hpp (axis_ekf.hpp holds the per-axis model).
//
// Late measurements: every cycle the filter stores, in a fixed ring, the time, the state and covariance
// at the start of the cycle, the heart-rate tracker's state (rate_tracker.hpp), the gradient applied
// over it and the measurements already applied inside it. A measurement stamped t_m in the past is
// applied at t_m: the filter goes back to the cycle that
// contains t_m, integrates to t_m, updates, and re-propagates through the stored gradients (re-applying
// the stored measurements) to the present. A measurement older than the ring is rejected, never applied
// at the wrong time.
//
// Calling context: the methods below run on the loop's real-time thread, once per cycle unless their
// comment says otherwise, and never block or allocate; constructors and reset() run at start-up.
#pragma once

#include "control/estimation/axis_ekf.hpp"
#include "control/estimation/change_detector.hpp"
#include "control/estimation/estimator_config.hpp"
#include "control/estimation/rate_tracker.hpp"
#include "control/state_estimator.hpp"

#include <array>
#include <cstdint>
#include <optional>

namespace ema::control::estimation {

class EkfStateEstimator final : public StateEstimator {
 public:
  /// cfg must have passed cfg.validate() (checked by assert in debug builds). All storage is inside
  /// the object: nothing is allocated after construction.
  explicit EkfStateEstimator(const EstimatorConfig& cfg);

  EkfStateEstimator(const EkfStateEstimator&) = delete;
  EkfStateEstimator& operator=(const EkfStateEstimator&) = delete;

  /// Restarts at first.position_m (axes beyond cfg.axes ignored) at time first.timestamp_ns, at rest,
  /// flow at its prior; clears the history, keeps the counters. A non-finite position is refused
  /// (counted in rejected_other, the estimator unchanged). Allocation-free.
  void reset(const PositionMeasurement& first) override;

  /// Integrates from the previous call (or the reset) to now_ns with applied_u_tpm held over the interval; a time that does
  /// not advance is ignored; a non-finite gradient is taken as 0. Before the first reset it does
  /// nothing and the estimate stays invalid.
  void propagate(std::int64_t now_ns, const AxisVector& applied_u_tpm) override;

  /// Called after propagate(). Returns
  ///  - kAccepted: applied at its timestamp (an initial measurement before any reset() resets);
  ///  - kRejectedNonFinite: a non-finite position on a used axis, or quality <= 0 (unusable);
  ///  - kRejectedFromFuture: timestamp after the last propagate() time;
  ///  - kRejectedTooOld: timestamp before the oldest stored cycle (counted in rejected_too_old);
  ///  - kRejectedOutlier: NIS above the gate, or a repeat of a frame already applied (same timestamp
  ///    and sequence), or a third measurement inside one loop cycle.
  /// Every rejection other than kRejectedTooOld is counted in rejected_other.
  MeasurementResult add_measurement(const PositionMeasurement& m) override;

  StateEstimate estimate() const override;
  EstimatorHealth health() const override;

  const EstimatorConfig& config() const { return cfg_; }
  /// Full per-axis state and covariance now (for tests and telemetry).
  const AxisStateVector& axis_state(int axis) const { return x_now_[static_cast<std::size_t>(axis)]; }
  const AxisCovariance& axis_covariance(int axis) const {
    return p_now_[static_cast<std::size_t>(axis)];
  }
  /// Steps in the flow the innovations' CUSUM detected (change_detector.hpp), each followed by re-opening
  /// the flow covariance at the estimated change time.
  std::uint32_t flow_changes_detected() const { return flow_changes_; }
  /// [Hz] The tracked heart rate now (the prior cfg.heart_rate_hz until the first updates).
  double heart_rate_hz() const;
  /// Takes the heart rate from elsewhere (a rate measured by an ECG, or a test's truth), clamped to the
  /// configured range, from the newest cycle on; the tracker goes on from it. A non-finite rate is
  /// ignored. Allocation-free.
  void set_heart_rate_hz(double hz);

 private:
  static constexpr int kMeasPerSlot = 2;

  struct StoredMeasurement {
    std::int64_t timestamp_ns = 0;
    AxisVector position_m = AxisVector::Zero();
    std::uint32_t sequence = 0;
  };

  /// One loop cycle [t_ns, t of the next slot): state at its start, before its measurements.
  struct Slot {
    std::int64_t t_ns = 0;
    AxisVector u_tpm = AxisVector::Zero();  ///< gradient applied over the cycle
    std::array<AxisStateVector, kMaxAxes> x{};
    std::array<AxisCovariance, kMaxAxes> p{};
    RateState rate;  ///< the heart-rate tracker at the start of the cycle
    std::array<StoredMeasurement, kMeasPerSlot> meas{};  ///< sorted by timestamp
    int n_meas = 0;
  };

  using States = std::array<AxisStateVector, kMaxAxes>;
  using Covariances = std::array<AxisCovariance, kMaxAxes>;

  Slot& slot(int age);  ///< age 0 is the newest (head) slot
  const Slot& slot(int age) const;
  void predict_all(States& x, Covariances& p, const RateState& rate, const AxisVector& u,
                   std::int64_t from_ns, std::int64_t to_ns) const;
  /// Updates every axis with z, and the heart rate with the turn the updates gave the fundamental
  /// (rate_tracker.hpp).
  void update_all(States& x, Covariances& p, RateState& rate, const AxisVector& z) const;
  /// From the slot's stored start, applies its measurements stamped <= until_ns in time order and
  /// integrates to until_ns.
  void run_slot(const Slot& s, std::int64_t until_ns, States& x, Covariances& p,
                RateState& rate) const;
  bool finite_on_axes(const AxisVector& v) const;
  void replay_from(int age);
  /// Re-opens the flow of slot s for a step (a CUSUM alarm, or a run of gated frames): one scale of the
  /// whole flow, f -> (1 + l) f with l of 1-sigma 1 (eq. 30 halves mean and pulse alike; the phase is
  /// kept), and the smallest resolvable step on the level alone (ekf_state_estimator.cpp).
  void reopen_flow_level(Slot& s) const;
  MeasurementResult reject(MeasurementResult why);
  /// Age of the slot whose cycle contains t_ns (t_ns within the ring's span).
  int age_of(std::int64_t t_ns) const;
  /// True when m repeats a frame already applied in s (same timestamp and sequence) or s is full.
  static bool slot_refuses(const Slot& s, const PositionMeasurement& m);
  /// NIS of m against the prior of slot s run to m's timestamp, over the used axes; z gets each axis's
  /// normalised innovation.
  double prior_nis(const Slot& s, const PositionMeasurement& m, AxisVector& z) const;
  /// Feeds the CUSUM with m's normalised innovations z; on an alarm re-opens the flow covariance at the
  /// estimated change time, replays to the present and returns true.
  bool flow_changed(const AxisVector& z, std::int64_t t_ns);
  /// m's NIS when it passes the gate on slot s (of the given age), re-opening the flow covariance after
  /// a run of gated frames; nothing when m is an outlier. Counts consecutive outliers and re-openings.
  std::optional<double> gate(Slot& s, int age, const PositionMeasurement& m);
  /// Stores m in s after the measurements stamped at or before it.
  static void insert_in_time_order(Slot& s, const PositionMeasurement& m);

  EstimatorConfig cfg_;
  std::array<AxisModel, kMaxAxes> models_;  ///< per axis: only the vessel axis carries flow states
  RateTrackerLimits rate_limits_;
  double r_m2_ = 0.0;
  double gate_nis_ = 0.0;
  std::int64_t starvation_ns_ = 0;
  /// The rotation of the harmonics over the last integration step (make_step_trig), a cache for
  /// predict_all: recomputed when the heart rate or the step differs.
  mutable StepTrig trig_ = make_step_trig(0.0, 0.0);

  std::array<Slot, kMaxHistory> ring_{};
  int capacity_ = 0;  ///< slots of ring_ in use as the ring (cfg.history_capacity)
  int head_ = 0;   ///< index of the newest slot
  int count_ = 0;  ///< slots in use (0 before the first reset)

  States x_now_{};
  Covariances p_now_{};
  RateState rate_now_;
  std::int64_t last_accept_ns_ = 0;      ///< loop time of the newest acceptance
  std::int64_t newest_meas_ns_ = 0;      ///< timestamp of the newest accepted measurement
  double last_nis_ = 0.0;
  int consecutive_outliers_ = 0;
  FlowChangeDetector changes_;
  std::uint32_t flow_changes_ = 0;
  std::uint32_t flow_reopened_ = 0;  ///< times a run of gated frames re-opened the flow covariance
  /// Gated frames in a row that re-open the flow covariance (fewer than max_consecutive_outliers, 5 by
  /// default, so a flow step is followed before the filter would call itself diverged).
  static constexpr int kReopenAfterOutliers = 2;
  std::uint32_t accepted_ = 0;
  std::uint32_t rejected_too_old_ = 0;
  std::uint32_t rejected_other_ = 0;
};

}  // namespace ema::control::estimation
