// One cycle of the control path after estimation: the law (GLC, or the PID baseline for comparison),
// gradient cap, allocation, anti-windup.
//
// Calling context: the methods below run on the loop's real-time thread, once per cycle unless their
// comment says otherwise, and never block or allocate; constructors and reset() run at start-up.
#pragma once

#include "control/allocation.hpp"
#include "control/authority.hpp"
#include "control/glc.hpp"
#include "control/gradient_cap.hpp"
#include "control/pid_baseline.hpp"

namespace ema::control {

/// Which law computes the request.
enum class ControlLawKind {
  kGlc,  ///< globally linearizing control (the product's law)
  kPid,  ///< PID on position without linearization (pid_baseline.hpp), for comparison only
};

struct ControlStackConfig {
  ControlLawKind law = ControlLawKind::kGlc;
  PlantCoefficients plant;
  GlcGains gains;
  PidGains pid;  ///< used when law == kPid (derive_pid_gains())
  int axes = 1;
  bool anti_windup = true;
  double gradient_cap_tpm = kGradientCapLimitTpm;  ///< [T/m] at most kGradientCapLimitTpm
  double dt_s = 1e-3;                  ///< [s] loop period
  ActuationMatrix actuation = ActuationMatrix::Zero(1, 1);  ///< [T/m/A] axes x coils
  CoilVector current_limit_a = CoilVector::Ones(1);          ///< [A] per coil
  /// the drag the GLC cancels and the authority check assumes: the vector form (the physics); kPerAxis
  /// only reproduces the former law for the drag study (tools/drag_study)
  DragModel drag = DragModel::kVector;
};

/// Everything one cycle decided.
struct ControlCycle {
  LawStep law;
  CapResult cap;
  AllocationResult alloc;
  AxisVector applied_tpm = AxisVector::Zero();  ///< [T/m] what the coils will make
  bool saturated = false;     ///< cap or current limits reduced the request
  bool non_finite = false;    ///< the law produced a non-finite request; zero current goes out
  bool authority_ok = true;   ///< holding the reference against the flow estimate fits within the cap and
                              ///< within every coil's current limit
};

class ControlStack {
 public:
  /// cfg must have passed the configuration checks (stability, cap, allocation).
  explicit ControlStack(const ControlStackConfig& cfg)
      : cfg_(cfg),
        glc_(cfg.plant, cfg.gains, cfg.axes, cfg.anti_windup, cfg.drag),
        pid_(cfg.pid, cfg.axes, cfg.anti_windup),
        cap_(cfg.gradient_cap_tpm),
        alloc_(cfg.actuation, cfg.current_limit_a) {}

  void reset() {
    glc_.reset();
    pid_.reset();
  }

  const ControlCycle& step(const Reference& ref, const StateEstimate& est) {
    ControlCycle& c = cycle_;
    const bool pid = cfg_.law == ControlLawKind::kPid;
    c.law = pid ? pid_.compute(ref, est) : glc_.compute(ref, est);
    c.cap = cap_.apply(c.law.request_tpm);
    c.non_finite = c.cap.non_finite;
    c.alloc = alloc_.allocate(c.cap.applied_tpm);
    c.applied_tpm = c.alloc.achieved_tpm;
    c.saturated = c.cap.saturated || c.alloc.limited;
    if (c.alloc.limited && !c.cap.saturated) {
      // Current limits reduced the request: the integrator must not wind up against them either.
      for (int k = 0; k < cfg_.axes; ++k)
        c.cap.clipped_direction[k] = (c.law.request_tpm[k] > 0.0) - (c.law.request_tpm[k] < 0.0);
    }
    if (pid) pid_.commit(c.law, c.cap, cfg_.dt_s);
    else glc_.commit(c.law, c.cap, cfg_.dt_s);
    // Authority: the steady gradient that the reference itself needs against the estimated flow, within
    // the cap and within every coil's current limit (the allocation would scale it down otherwise).
    const AxisVector ff =
        feedforward_gradient_tpm(cfg_.plant, ref.velocity_mps, ref.accel_mps2, est.flow_mps, cfg_.axes, cfg_.drag);
    c.authority_ok = ff.norm() <= cap_.cap_tpm() && !alloc_.allocate(ff).limited;
    return c;
  }

  const ControlCycle& step_result() const { return cycle_; }
  const GlcController& glc() const { return glc_; }
  const PidBaseline& pid() const { return pid_; }
  const Allocator& allocator() const { return alloc_; }
  const ControlStackConfig& config() const { return cfg_; }

 private:
  ControlStackConfig cfg_;
  GlcController glc_;
  PidBaseline pid_;
  GradientCap cap_;
  Allocator alloc_;
  ControlCycle cycle_;
};

}  // namespace ema::control
