#include "firmware/sim/sim_session.hpp"

#include "control/control_stack.hpp"
#include "control/estimation/ekf_state_estimator.hpp"
#include "firmware/controller_loop.hpp"
#include "firmware/wiring.hpp"
#include "sim_hal/faulty_estimator.hpp"
#include "sim_hal/scripted_joystick.hpp"
#include "sim_hal/sim_coil_drivers.hpp"
#include "sim_hal/sim_plant.hpp"
#include "sim_hal/sim_position_sensor.hpp"
#include "sim_hal/truth_estimator.hpp"
#include "sim_hal/virtual_clock.hpp"

#include <cmath>
#include <memory>
#include <utility>

namespace ema::firmware {
namespace {

/// Telemetry sink of the simulation: adds the plant's truth and hands each cycle on.
class SimTelemetry final : public hal::TelemetrySink {
 public:
  SimTelemetry(const sim::SimPlant& plant, SummaryAccumulator& summary, const SimCycleObserver& observer)
      : plant_(plant), summary_(summary), observer_(observer) {}

  void record(const hal::TelemetryRecord& r) override {
    row_.record = r;
    row_.truth = PlantTruth{plant_.position_m(), plant_.velocity_mps(), plant_.flow_mps()};
    summary_.add(r, row_.truth->position_m);
    if (observer_) observer_(row_);
  }

 private:
  const sim::SimPlant& plant_;
  SummaryAccumulator& summary_;
  const SimCycleObserver& observer_;
  LogRow row_;
};

std::unique_ptr<control::StateEstimator> make_estimator(const ControllerConfig& cfg, const sim::SimPlant& plant) {
  if (cfg.estimator == EstimatorKind::kTruth)
    return std::make_unique<sim::TruthEstimator>(plant, cfg.flow_knowledge == FlowKnowledge::kKnown);
  return make_measurement_estimator(cfg);
}

}  // namespace

sim::SimPlantConfig plant_config(const Scenario& cfg) {
  sim::SimPlantConfig pc;
  pc.plant = cfg.plant;
  pc.axes = cfg.axes;
  pc.flow = cfg.sim.flow;
  pc.flow_axis = cfg.sim.flow_axis;
  pc.actuation = cfg.actuation * (1.0 + cfg.sim.actuation_error);
  pc.coil_time_constant_s = cfg.sim.coil_time_constant_s;
  pc.substep_s = cfg.sim.substep_s;
  pc.initial_position_m = cfg.sim.initial_position_m;
  pc.drag = cfg.sim.drag;
  return pc;
}

/// Everything the session owns, in construction order: each part is built from the ones above it.
struct SimSession::Parts {
  Parts(const Scenario& cfg, SimCycleObserver on_cycle, const PositionRelay& relay_factory)
      : observer(std::move(on_cycle)),
        period_ns(loop_period_ns(cfg)),
        plant(plant_config(cfg)),
        sensor(cfg.sim.sensor),
        relay(relay_factory ? relay_factory(sensor) : nullptr),
        joystick(clock, cfg.sim.joystick.data(), cfg.sim.joystick.size(), cfg.sim.joystick_disconnect_after_s,
                 cfg.sim.joystick_disconnect_until_s),
        drivers(plant, static_cast<int>(cfg.actuation.cols()), cfg.sim.faults),
        estimator(make_estimator(cfg, plant)),
        faulty_estimator(*estimator, cfg.sim.estimate_non_finite_after_s, cfg.sim.estimate_non_finite_until_s),
        stack(make_stack_config(cfg)),
        shaper(cfg.shaper, cfg.axes, cfg.period_s()),
        summary(cfg.max_relative_speed_mps, !cfg.stability.stable),
        telemetry(plant, summary, observer),
        loop(make_loop_config(cfg),
             LoopPorts{clock, relay ? *relay : static_cast<hal::PositionSource&>(sensor), joystick, drivers, drivers,
                       telemetry, watchdog},
             faulty_estimator, stack, shaper),
        frame_ns(sensor.period_ns()),
        flow(cfg.sim.flow),
        rate_taker(cfg.sim.heart_rate_known ? dynamic_cast<control::estimation::EkfStateEstimator*>(estimator.get())
                                            : nullptr) {}

  SimCycleObserver observer;
  std::int64_t period_ns;
  sim::SimPlant plant;
  sim::VirtualClock clock;
  sim::SimPositionSensor sensor;
  std::unique_ptr<hal::PositionSource> relay;  ///< null: the loop polls the sensor itself
  sim::ScriptedJoystick joystick;
  sim::SimCoilDrivers drivers;
  hal::Watchdog watchdog;
  std::unique_ptr<control::StateEstimator> estimator;
  sim::FaultyEstimator faulty_estimator;  ///< what the loop sees: the estimator with its injected faults
  control::ControlStack stack;
  control::ReferenceShaper shaper;
  SummaryAccumulator summary;
  SimTelemetry telemetry;
  ControllerLoop loop;
  std::int64_t frame_ns;           ///< [ns] tracker frame period
  std::int64_t next_frame_ns = 0;  ///< [ns] the tracker's next frame instant
  std::int64_t cycle = 0;          ///< cycles run so far
  control::FlowProfile flow;       ///< the plant's flow, for its true heart rate
  /// the Kalman estimator handed the true heart rate each cycle (sim.heart_rate_known), else null
  control::estimation::EkfStateEstimator* rate_taker = nullptr;
};

SimSession::SimSession(const Scenario& cfg, SimCycleObserver on_cycle, const PositionRelay& relay)
    : parts_(std::make_unique<Parts>(cfg, std::move(on_cycle), relay)) {}

SimSession::~SimSession() = default;

void SimSession::step() {
  Parts& b = *parts_;
  const std::int64_t t = b.cycle * b.period_ns;
  // The tracker images the robot at its own frame instants, between the loop's cycles.
  while (b.next_frame_ns <= t) {
    b.plant.advance_to(b.next_frame_ns);
    b.sensor.capture(b.next_frame_ns, b.plant.position_m());
    b.next_frame_ns += b.frame_ns;
  }
  b.plant.advance_to(t);
  b.sensor.set_now(t);
  b.clock.set_ns(t);
  b.loop.cycle();
  // After the cycle, so that the estimator's newest cycle (its reset at the first) carries the true rate
  // into the propagation to the next.
  if (b.rate_taker) b.rate_taker->set_heart_rate_hz(b.flow.heart_rate_hz(control::to_seconds(t)));
  ++b.cycle;
}

ControllerLoop& SimSession::loop() { return parts_->loop; }

RunSummary SimSession::summary() const { return parts_->summary.finish(); }

const sim::SimCoilDrivers& SimSession::drivers() const { return parts_->drivers; }

void SimSession::interrupt() {
  parts_->loop.request_shutdown();
  step();
  parts_->summary.mark_interrupted();
}

RunSummary run_simulation(const Scenario& cfg, const SimCycleObserver& on_cycle, const std::atomic<bool>* stop,
                          const PositionRelay& relay, hal::EventSink* events) {
  SimSession session(cfg, on_cycle, relay);
  session.loop().set_event_sink(events);
  const auto cycles = static_cast<std::int64_t>(std::llround(cfg.sim.duration_s * cfg.rate_hz));
  for (std::int64_t k = 0; k <= cycles; ++k) {
    if (stop && stop->load(std::memory_order_relaxed)) {
      session.interrupt();
      break;
    }
    session.step();
  }
  return session.summary();
}

}  // namespace ema::firmware
