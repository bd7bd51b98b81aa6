#include "firmware/controller_loop.hpp"

namespace ema::firmware {

ControllerLoop::ControllerLoop(const LoopConfig& cfg, const LoopPorts& ports,
                               control::StateEstimator& estimator, control::ControlStack& stack,
                               control::ReferenceShaper& shaper)
    : cfg_(cfg), ports_(ports), estimator_(estimator), stack_(stack), shaper_(shaper) {
  record_.axes = cfg_.axes;
  record_.coils = ports_.coils.coil_count();
}

void ControllerLoop::latch_fault(std::uint32_t bits) {
  fault_flags_ |= bits;
  state_ = LoopState::kFault;
}

void ControllerLoop::enter_safe_state() {
  ports_.coils.write_safe_state();
  applied_u_tpm_.setZero();
}

const control::AxisVector& ControllerLoop::waypoint_target(double t_s) {
  while (waypoint_index_ + 1 < cfg_.waypoint_count && cfg_.waypoints[waypoint_index_ + 1].t_s <= t_s)
    ++waypoint_index_;
  return cfg_.waypoints[waypoint_index_].position_m;
}

void ControllerLoop::cycle() {
  const std::int64_t now = ports_.clock.now_ns();
  const double t_s = control::to_seconds(now);
  ++cycles_;
  ports_.watchdog.kick();
  const hal::JoystickState js = ports_.joystick.read();
  const std::optional<control::PositionMeasurement> meas = ports_.position.poll();
  const hal::DriverReport& drivers = ports_.drivers.poll(now);

  record_.t_ns = now;
  record_.saturated = false;

  // Guard clauses first: faults latch and command zero current in this same cycle.
  if (drivers.bus_off || drivers.interface_down) latch_fault(kFaultBus);
  else if (!drivers.all_healthy()) latch_fault(kFaultDriver);

  if (state_ == LoopState::kWaitingForPosition && meas && meas->position_m.allFinite()) {
    // Acquire: the estimator, the reference and the integral all start from where the robot is.
    estimator_.reset(*meas);
    shaper_.reset(meas->position_m);
    stack_.reset();
    state_ = LoopState::kRunning;
  } else if (state_ == LoopState::kRunning) {
    estimator_.propagate(now, applied_u_tpm_);
    if (meas) estimator_.add_measurement(*meas);
    const control::EstimatorHealth h = estimator_.health();
    if (cfg_.fault_on_estimator_starvation && (h.starved || h.diverged)) latch_fault(kFaultEstimator);
  }

  if (state_ != LoopState::kRunning) {
    enter_safe_state();
  } else {
    const control::StateEstimate est = estimator_.estimate();
    control::AxisVector deflection = control::AxisVector::Zero();
    for (int k = 0; k < cfg_.axes; ++k) deflection[k] = js.deflection[static_cast<unsigned>(k)];
    const control::Reference& ref = (cfg_.reference_mode == ReferenceMode::kWaypoints)
                                        ? shaper_.step_to(waypoint_target(t_s))
                                        : shaper_.step_rate(deflection, js.deadman && js.connected);
    const control::ControlCycle& c = stack_.step(ref, est);
    if (c.non_finite) {
      latch_fault(kFaultNonFiniteOutput);
      enter_safe_state();
    } else {
      ports_.coils.write_currents(c.alloc.current_a);
      applied_u_tpm_ = c.applied_tpm;
    }
    record_.y_m = est.position_m;
    record_.yd_m = ref.position_m;
    record_.yd_dot_mps = ref.velocity_mps;
    record_.e_m = c.glc.error_m;
    record_.vhat_mps = est.velocity_mps;
    record_.vfhat_mps = est.flow_mps;
    record_.uraw_tpm = c.glc.request_tpm;
    record_.v_outer_m = c.glc.outer_v_m;
    record_.u_tpm = applied_u_tpm_;
    record_.current_a.head(c.alloc.current_a.size()) = c.non_finite ? c.alloc.current_a * 0.0 : c.alloc.current_a;
    record_.saturated = c.saturated;
    record_.authority_ok = c.authority_ok;
  }
  if (state_ != LoopState::kRunning) {
    record_.u_tpm.setZero();
    record_.current_a.setZero();
  }
  record_.state = static_cast<std::uint8_t>(state_);
  record_.fault_flags = fault_flags_;
  ports_.telemetry.record(record_);
}

}  // namespace ema::firmware
