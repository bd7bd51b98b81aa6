// Per-cycle telemetry leaving the loop.
//
// Calling context: the methods below run on the loop's real-time thread, once per cycle unless their
// comment says otherwise, and never block or allocate; constructors and reset() run at start-up.
#pragma once

#include "control/types.hpp"
#include "hal/coil_bus.hpp"

#include <array>
#include <limits>

#include <cstdint>

namespace ema::hal {

/// One cycle of the loop, as the operator and the log see it.
struct TelemetryRecord {
  std::int64_t t_ns = 0;  ///< [ns] cycle time
  int axes = 0;           ///< number of configured axes
  int coils = 0;          ///< number of configured coils
  control::AxisVector y_m = control::AxisVector::Zero();         ///< [m] position the law used
  control::AxisVector yd_m = control::AxisVector::Zero();        ///< [m] reference y_d
  control::AxisVector yd_dot_mps = control::AxisVector::Zero();  ///< [m/s] y_d'
  control::AxisVector e_m = control::AxisVector::Zero();         ///< [m] y_d - y
  control::AxisVector vhat_mps = control::AxisVector::Zero();    ///< [m/s] velocity estimate
  control::AxisVector vfhat_mps = control::AxisVector::Zero();   ///< [m/s] flow estimate
  control::AxisVector u_tpm = control::AxisVector::Zero();       ///< [T/m] applied, after the cap
  control::AxisVector uraw_tpm = control::AxisVector::Zero();    ///< [T/m] requested, before the cap
  control::AxisVector v_outer_m = control::AxisVector::Zero();   ///< [m] outer-loop v (eq. 22) the law linearised to
  control::CoilVector current_a = control::CoilVector::Zero(control::kMaxCoils);  ///< [A] setpoints
  bool saturated = false;        ///< the gradient cap or a current limit reduced this cycle's request
  bool authority_ok = true;      ///< holding the reference is feasible within the cap (docs/physics.md sec. 4)
  std::uint8_t limited_by = 0;   ///< what reduced this cycle's request (firmware-defined bits: cap, current limit)
  std::uint8_t arm_blockers = 0; ///< what arming lacked this cycle (firmware-defined bits)
  std::uint8_t state = 0;        ///< supervisor state (firmware-defined)
  std::uint32_t fault_flags = 0; ///< latched fault sources (firmware-defined)
  // What the live view shows beside the law (docs/telemetry.md): the tracker, the estimator, the drivers.
  std::uint64_t measurements = 0;  ///< position measurements the source handed over since start
  double tracker_latency_s = std::numeric_limits<double>::quiet_NaN();  ///< [s] age of the newest one on arrival
  double estimator_age_s = 0.0;    ///< [s] age of the estimator's newest accepted measurement
  double estimator_sigma_m = 0.0;  ///< [m] largest position 1-sigma of any axis
  double estimator_nis = 0.0;      ///< normalised innovation squared of the last accepted measurement
  std::uint32_t estimator_accepted = 0;  ///< measurements the estimator applied since start
  /// [m] position 1-sigma of each axis (estimator_sigma_m is their largest)
  control::AxisVector estimator_position_sigma_m = control::AxisVector::Zero();
  bool estimator_starved = false;
  bool estimator_diverged = false;
  int driver_nodes = 0;            ///< driver nodes in node_temperature_c, in the link's node order
  /// [degC] hottest output stage each node reported in its newest status frames; NaN: no reading
  std::array<float, kMaxDriverNodes> node_temperature_c{};
};

/// Where telemetry goes. The loop calls record() once per cycle.
class TelemetrySink {
 public:
  virtual ~TelemetrySink() = default;
  virtual void record(const TelemetryRecord& r) = 0;
};

}  // namespace ema::hal
