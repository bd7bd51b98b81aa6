#include "firmware/sim_session.hpp"

#include "control/control_stack.hpp"
#include "control/estimation/ekf_state_estimator.hpp"
#include "control/model_observer.hpp"
#include "firmware/controller_loop.hpp"
#include "sim_hal/scripted_joystick.hpp"
#include "sim_hal/sim_coil_drivers.hpp"
#include "sim_hal/sim_plant.hpp"
#include "sim_hal/sim_position_sensor.hpp"
#include "sim_hal/truth_estimator.hpp"
#include "sim_hal/virtual_clock.hpp"

#include <cmath>
#include <memory>

namespace ema::firmware {
namespace {

/// Telemetry sink of the simulation: adds the plant's truth and hands each cycle on.
class SimTelemetry final : public hal::TelemetrySink {
 public:
  SimTelemetry(const sim::SimPlant& plant, SummaryAccumulator& summary, const SimCycleObserver& observer)
      : plant_(plant), summary_(summary), observer_(observer) {}

  void record(const hal::TelemetryRecord& r) override {
    sample_.record = r;
    sample_.y_true_m = plant_.position_m();
    sample_.v_true_mps = plant_.velocity_mps();
    sample_.vf_true_mps = plant_.flow_mps();
    summary_.add(r, sample_.y_true_m);
    if (observer_) observer_(sample_);
  }

 private:
  const sim::SimPlant& plant_;
  SummaryAccumulator& summary_;
  const SimCycleObserver& observer_;
  SimSample sample_;
};

}  // namespace

RunSummary run_simulation(const ControllerConfig& cfg, const SimCycleObserver& on_cycle) {
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / cfg.rate_hz));

  sim::SimPlantConfig pc;
  pc.plant = cfg.plant;
  pc.axes = cfg.axes;
  pc.flow = cfg.sim.flow;
  pc.flow_axis = cfg.sim.flow_axis;
  pc.actuation = cfg.actuation * (1.0 + cfg.sim.actuation_error);
  pc.coil_time_constant_s = cfg.sim.coil_time_constant_s;
  pc.substep_s = cfg.sim.substep_s;
  pc.initial_position_m = cfg.sim.initial_position_m;
  sim::SimPlant plant(pc);

  sim::VirtualClock clock;
  sim::SimPositionSensor sensor(cfg.sim.sensor);
  sim::ScriptedJoystick joystick(clock, cfg.sim.joystick.data(), cfg.sim.joystick.size(),
                                 cfg.sim.joystick_disconnect_after_s);
  sim::SimCoilDrivers drivers(plant, static_cast<int>(cfg.actuation.cols()), cfg.sim.faults);
  hal::Watchdog watchdog;

  std::unique_ptr<control::StateEstimator> estimator;
  if (cfg.estimator == EstimatorKind::kTruth) {
    estimator = std::make_unique<sim::TruthEstimator>(plant, cfg.flow_knowledge == FlowKnowledge::kKnown);
  } else if (cfg.estimator == EstimatorKind::kKalman) {
    estimator = std::make_unique<control::estimation::EkfStateEstimator>(cfg.kalman);
  } else {
    estimator = std::make_unique<control::ModelObserver>(cfg.observer);
  }

  control::ControlStackConfig sc;
  sc.plant = cfg.plant;
  sc.gains = cfg.gains;
  sc.law = cfg.law.law == ControlLaw::kPid ? control::ControlLawKind::kPid : control::ControlLawKind::kGlc;
  sc.pid = cfg.law.pid;
  sc.axes = cfg.axes;
  sc.anti_windup = cfg.anti_windup;
  sc.cap_tpm = cfg.cap_tpm;
  sc.dt_s = cfg.period_s();
  sc.actuation = cfg.actuation;
  sc.current_limit_a = cfg.current_limit_a;
  control::ControlStack stack(sc);
  control::ReferenceShaper shaper(cfg.shaper, cfg.axes, cfg.period_s());

  LoopConfig lc;
  lc.axes = cfg.axes;
  lc.period_ns = period_ns;
  lc.reference_mode = cfg.reference_mode;
  lc.waypoint_count = cfg.waypoints.size();
  for (std::size_t i = 0; i < cfg.waypoints.size(); ++i) lc.waypoints[i] = cfg.waypoints[i];
  lc.estimator_faults = cfg.estimator != EstimatorKind::kTruth;
  lc.position_timeout_ns = static_cast<std::int64_t>(cfg.supervisor.position_timeout_s * 1e9);
  lc.workspace_min_m = cfg.supervisor.workspace_min_m;
  lc.workspace_max_m = cfg.supervisor.workspace_max_m;
  lc.joystick_timeout_ns = static_cast<std::int64_t>(cfg.supervisor.joystick_timeout_s * 1e9);
  lc.e2e_fault_count = cfg.supervisor.e2e_fault_count;
  lc.e2e_window_s = cfg.supervisor.e2e_window_s;

  SummaryAccumulator summary(cfg.max_relative_speed_mps);
  SimTelemetry telemetry(plant, summary, on_cycle);
  ControllerLoop loop(lc, LoopPorts{clock, sensor, joystick, drivers, drivers, telemetry, watchdog}, *estimator,
                      stack, shaper);

  const auto cycles = static_cast<std::int64_t>(std::llround(cfg.sim.duration_s * cfg.rate_hz));
  const std::int64_t frame_ns = sensor.period_ns();
  std::int64_t next_frame_ns = 0;
  for (std::int64_t k = 0; k <= cycles; ++k) {
    const std::int64_t t = k * period_ns;
    // The tracker images the robot at its own frame instants, between the loop's cycles.
    while (next_frame_ns <= t) {
      plant.advance_to(next_frame_ns);
      sensor.capture(next_frame_ns, plant.position_m());
      next_frame_ns += frame_ns;
    }
    plant.advance_to(t);
    sensor.set_now(t);
    clock.set_ns(t);
    loop.cycle();
  }
  return summary.finish();
}

}  // namespace ema::firmware
