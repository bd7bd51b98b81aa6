#include "firmware/sim_session.hpp"

#include "control/control_stack.hpp"
#include "firmware/controller_loop.hpp"
#include "firmware/wiring.hpp"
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
  const std::int64_t period_ns = loop_period_ns(cfg);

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
  if (cfg.estimator == EstimatorKind::kTruth)
    estimator = std::make_unique<sim::TruthEstimator>(plant, cfg.flow_knowledge == FlowKnowledge::kKnown);
  else
    estimator = make_measurement_estimator(cfg);

  control::ControlStack stack(make_stack_config(cfg));
  control::ReferenceShaper shaper(cfg.shaper, cfg.axes, cfg.period_s());

  SummaryAccumulator summary(cfg.max_relative_speed_mps);
  SimTelemetry telemetry(plant, summary, on_cycle);
  ControllerLoop loop(make_loop_config(cfg), LoopPorts{clock, sensor, joystick, drivers, drivers, telemetry, watchdog},
                      *estimator, stack, shaper);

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
