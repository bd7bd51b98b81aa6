#include "firmware/wiring.hpp"

#include "control/estimation/ekf_state_estimator.hpp"
#include "control/model_observer.hpp"

#include <cmath>
#include <stdexcept>

namespace ema::firmware {

std::int64_t loop_period_ns(const ControllerConfig& cfg) {
  return static_cast<std::int64_t>(std::llround(1e9 / cfg.rate_hz));
}

control::ControlStackConfig make_stack_config(const ControllerConfig& cfg) {
  control::ControlStackConfig sc;
  sc.plant = cfg.plant;
  sc.gains = cfg.gains;
  sc.law = cfg.law.law;
  sc.drag = cfg.law.drag;
  sc.pid = cfg.law.pid;
  sc.axes = cfg.axes;
  sc.anti_windup = cfg.anti_windup;
  sc.gradient_cap_tpm = cfg.gradient_cap_tpm;
  sc.dt_s = cfg.period_s();
  sc.actuation = cfg.actuation;
  sc.current_limit_a = cfg.current_limit_a;
  return sc;
}

LoopConfig make_loop_config(const ControllerConfig& cfg) {
  LoopConfig lc;
  lc.axes = cfg.axes;
  lc.period_ns = loop_period_ns(cfg);
  lc.reference_mode = cfg.reference_mode;
  lc.waypoint_count = cfg.waypoints.size();
  for (std::size_t i = 0; i < cfg.waypoints.size(); ++i) lc.waypoints[i] = cfg.waypoints[i];
  lc.estimator_faults = cfg.estimator != EstimatorKind::kTruth;
  lc.joystick_timeout_ns = static_cast<std::int64_t>(cfg.supervisor.joystick_timeout_s * 1e9);
  FaultDetectorConfig& f = lc.detection;
  f.axes = cfg.axes;
  f.period_ns = lc.period_ns;
  f.position_timeout_ns = static_cast<std::int64_t>(cfg.supervisor.position_timeout_s * 1e9);
  f.workspace_min_m = cfg.supervisor.workspace_min_m;
  f.workspace_max_m = cfg.supervisor.workspace_max_m;
  f.e2e_fault_count = cfg.supervisor.e2e_fault_count;
  f.e2e_window_ns = static_cast<std::int64_t>(std::llround(cfg.supervisor.e2e_window_s * 1e9));
  f.position_frozen_frames = cfg.supervisor.position_frozen_frames;
  return lc;
}

std::unique_ptr<control::StateEstimator> make_measurement_estimator(const ControllerConfig& cfg) {
  if (cfg.estimator == EstimatorKind::kKalman)
    return std::make_unique<control::estimation::EkfStateEstimator>(cfg.kalman);
  return std::make_unique<control::ModelObserver>(cfg.observer);
}

rt::RunnerConfig runner_config(const ControllerConfig& cfg) {
  rt::RunnerConfig rc;
  rc.period_ns = loop_period_ns(cfg);
  rc.overrun_fault_count = cfg.supervisor.overrun_fault_count;
  rc.rt.priority = cfg.runtime.priority;
  rc.rt.lock_memory = cfg.runtime.lock_memory;
  rc.rt.cpu = cfg.runtime.cpu;
  rc.rt.hold_cpu_dma_latency = cfg.runtime.hold_cpu_dma_latency;
  if (auto err = rc.validate()) throw std::runtime_error(cfg.file + ": [runtime] " + *err);
  return rc;
}

}  // namespace ema::firmware
