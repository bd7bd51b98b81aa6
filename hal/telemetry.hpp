// Per-cycle telemetry leaving the loop.
//
// Calling context: the methods below run on the loop's real-time thread, once per cycle unless their
// comment says otherwise, and never block or allocate; constructors and reset() run at start-up.
#pragma once

#include "control/types.hpp"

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
};

/// Where telemetry goes. The loop calls record() once per cycle.
class TelemetrySink {
 public:
  virtual ~TelemetrySink() = default;
  virtual void record(const TelemetryRecord& r) = 0;
};

}  // namespace ema::hal
