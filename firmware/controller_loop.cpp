#include "firmware/controller_loop.hpp"

#include "firmware/loop_events.hpp"
#include "firmware/run_summary.hpp"

#include <algorithm>
#include <cmath>

namespace ema::firmware {

ControllerLoop::ControllerLoop(const LoopConfig& cfg, const LoopPorts& ports,
                               control::StateEstimator& estimator, control::ControlStack& stack,
                               control::ReferenceShaper& shaper)
    : cfg_(cfg), ports_(ports), estimator_(estimator), stack_(stack), shaper_(shaper), detector_(cfg.detection) {
  record_.axes = cfg_.axes;
  record_.coils = ports_.coils.coil_count();
  zero_a_ = control::CoilVector::Zero(ports_.coils.coil_count());
}

const control::AxisVector& ControllerLoop::waypoint_target(double t_s) {
  while (waypoint_index_ + 1 < cfg_.waypoint_count && cfg_.waypoints[waypoint_index_ + 1].t_s <= t_s)
    ++waypoint_index_;
  return cfg_.waypoints[waypoint_index_].position_m;
}

void ControllerLoop::command_zero(bool safe_state) {
  const SupervisorState prev = static_cast<SupervisorState>(record_.state);
  const bool entering = prev != SupervisorState::kFault && prev != SupervisorState::kShutdown;
  // The safe state (zero current and the drivers told to stop) is sent on entry; afterwards zero
  // setpoints keep flowing so every driver sees a live, de-energized controller.
  count_write(safe_state && entering ? ports_.coils.write_safe_state() : ports_.coils.write_currents(zero_a_));
  applied_u_tpm_.setZero();
}

ControllerLoop::Inputs ControllerLoop::read_inputs() {
  Inputs in;
  in.now_ns = ports_.clock.now_ns();
  ports_.watchdog.kick();
  in.joystick = ports_.joystick.read();
  in.measurement = ports_.position.poll();
  in.drivers = &ports_.drivers.poll(in.now_ns);
  if (in.measurement) {
    detector_.on_measurement(in.now_ns, *in.measurement);
    ++record_.measurements;
    record_.tracker_latency_s = control::to_seconds(in.now_ns - in.measurement->timestamp_ns);
  }
  return in;
}

void ControllerLoop::update_estimator(const Inputs& in) {
  const bool usable = in.measurement && detector_.position_acceptable() && in.measurement->quality > 0.0;
  // The estimator runs from the first usable measurement on, in every state (with the gradient actually
  // applied, zero when disarmed), so it has converged when the operator arms.
  if (!estimator_started_) {
    if (usable) {
      estimator_.reset(*in.measurement);
      estimator_started_ = true;
    }
  } else {
    estimator_.propagate(in.now_ns, applied_u_tpm_);
    if (usable) estimator_.add_measurement(*in.measurement);
  }
  const control::EstimatorHealth health = estimator_.health();
  estimator_unhealthy_ = cfg_.estimator_faults && (health.starved || health.diverged);
  record_.estimator_age_s = health.time_since_measurement_s;
  record_.estimator_sigma_m = health.position_sigma_m.head(cfg_.axes).maxCoeff();
  record_.estimator_nis = health.nis;
  record_.estimator_accepted = health.accepted;
  record_.estimator_position_sigma_m = health.position_sigma_m;
  record_.estimator_starved = health.starved;
  record_.estimator_diverged = health.diverged;
}

const SupervisorDecision& ControllerLoop::supervise(const Inputs& in) {
  const SupervisorState before = supervisor_.state();
  CycleEvents events;
  events.closed_loop = before == SupervisorState::kTracking || before == SupervisorState::kHold;
  events.estimator_unhealthy = estimator_unhealthy_;
  events.overrun = overrun_.exchange(false, std::memory_order_relaxed);
  events.non_finite_output = pending_non_finite_;
  pending_non_finite_ = false;
  SupervisorInputs s;
  s.faults = detector_.detect(in.now_ns, *in.drivers, before, events);
  s.drivers_ready = in.drivers->all_healthy();
  s.estimator_ready = estimator_started_ && !estimator_unhealthy_;
  s.position_valid = estimator_started_ && detector_.position_valid(in.now_ns);
  const hal::JoystickState& js = in.joystick;
  s.deadman = js.deadman && js.connected && in.now_ns - js.timestamp_ns <= cfg_.joystick_timeout_ns;
  s.reset_request = js.reset;
  s.shutdown_request = shutdown_.load(std::memory_order_relaxed);
  record_.arm_blockers = static_cast<std::uint8_t>((s.drivers_ready ? 0 : kArmDrivers) |
                                                   (s.position_valid ? 0 : kArmPosition) |
                                                   (s.estimator_ready ? 0 : kArmEstimator) | (s.deadman ? 0 : kArmDeadman));
  const std::uint32_t latched_before = supervisor_.latched_faults();
  const SupervisorDecision& d = supervisor_.step(s);
  if (d.reset_drivers) {
    ports_.drivers.request_reset();
    // An estimator still starved or diverged would refuse arming for ever (a diverged one need not come
    // back by itself): the accepted reset starts it again from the next usable measurement.
    if (estimator_unhealthy_) estimator_started_ = false;
  }
  if (events_)
    report_cycle_events(*events_, SupervisedCycle{in.now_ns, before, latched_before, &s, &d, in.drivers, &detector_, &record_});
  return d;
}

bool ControllerLoop::act_closed_loop(const Inputs& in, const SupervisorDecision& d,
                                     const control::StateEstimate& est) {
  if (d.start_tracking) {
    // Bumpless: the reference and the integral start from where the robot is.
    shaper_.reset(est.position_m);
    stack_.reset();
  }
  control::AxisVector deflection = control::AxisVector::Zero();
  for (int k = 0; k < cfg_.axes; ++k) deflection[k] = in.joystick.deflection[static_cast<unsigned>(k)];
  const bool waypoints = cfg_.reference_mode == ReferenceMode::kWaypoints;
  const control::Reference& ref = (waypoints && d.operator_moves)
                                      ? shaper_.step_to(waypoint_target(control::to_seconds(in.now_ns)))
                                      : shaper_.step_rate(deflection, d.operator_moves && !waypoints);
  const control::ControlCycle& c = stack_.step(ref, est);
  record_.yd_m = ref.position_m;
  record_.yd_dot_mps = ref.velocity_mps;
  record_.e_m = c.law.error_m;
  record_.uraw_tpm = c.law.request_tpm;
  record_.v_outer_m = c.law.outer_v_m;
  record_.saturated = c.saturated;
  record_.limited_by = static_cast<std::uint8_t>((c.cap.saturated ? kLimitedByCap : 0) |
                                                 (c.alloc.limited ? kLimitedByCurrent : 0));
  record_.authority_ok = c.authority_ok;
  if (c.non_finite) {
    // Zero current now; the fault latches in the supervisor's next step through the pending bit.
    pending_non_finite_ = true;
    return false;
  }
  count_write(ports_.coils.write_currents(c.alloc.current_a));
  applied_u_tpm_ = c.applied_tpm;
  record_.current_a.head(c.alloc.current_a.size()) = c.alloc.current_a;
  return true;
}

void ControllerLoop::record(const SupervisorDecision& d, bool energized) {
  if (!energized) record_.current_a.setZero();
  record_.u_tpm = applied_u_tpm_;
  record_.state = static_cast<std::uint8_t>(d.state);
  record_.fault_flags = d.latched_faults;
  ports_.telemetry.record(record_);
}

void ControllerLoop::record_drivers(const hal::DriverReport& r) {
  record_.driver_nodes = r.node_count;
  for (int i = 0; i < r.node_count; ++i)
    record_.node_temperature_c[static_cast<unsigned>(i)] = r.nodes[static_cast<unsigned>(i)].temperature_c;
}

void ControllerLoop::cycle() {
  const Inputs in = read_inputs();
  ++cycles_;
  update_estimator(in);
  const SupervisorDecision& d = supervise(in);
  ports_.coils.report_state(controller_state(d.state));

  record_.t_ns = in.now_ns;
  record_.saturated = false;
  record_.limited_by = 0;
  record_.authority_ok = true;
  const control::StateEstimate est = estimator_.estimate();
  record_.y_m = est.position_m;
  record_.vhat_mps = est.velocity_mps;
  record_.vfhat_mps = est.flow_mps;
  record_drivers(*in.drivers);
  const bool energized = d.closed_loop && act_closed_loop(in, d, est);
  if (!energized) command_zero(d.safe_state || pending_non_finite_);
  record(d, energized);
}

}  // namespace ema::firmware
