#include "firmware/sim/scenario.hpp"

#include "firmware/sim/sim_settings.hpp"

#include <algorithm>
#include <cmath>

namespace ema::firmware {
namespace {

namespace st = settings;

void read_flow(Section f, const ControllerConfig& c, SimulationConfig& m) {
  const std::string profile = f.choice(st::sim_flow::profile);
  m.flow.kind = profile == "constant" ? control::FlowKind::kConstant
                : profile == "eq29"   ? control::FlowKind::kPulsatile
                                      : control::FlowKind::kPulsatileHalved;
  m.flow.mean_mps = f.number(st::sim_flow::mean_mps);
  m.flow.pulse_amplitude = f.number(st::sim_flow::pulse_amplitude);
  m.flow.pulse_frequency_hz = f.number(st::sim_flow::pulse_frequency_hz);
  m.flow.halve_after_s = f.number(st::sim_flow::halve_after_s);
  m.flow_axis = f.integer(st::sim_flow::axis, 0, c.axes - 1);
  f.finish();
}

void read_sensor(Section n, const ControllerConfig& c, SimulationConfig& m) {
  m.sensor.axes = c.axes;
  m.sensor.rate_hz = n.number(st::sim_sensor::rate_hz);
  m.sensor.latency_s = n.number(st::sim_sensor::latency_s);
  m.sensor.noise_sigma_m = n.number(st::sim_sensor::noise_sigma_m);
  m.sensor.seed = static_cast<std::uint64_t>(n.integer(st::sim_sensor::seed));
  m.sensor.stop_after_s = n.number(st::sim_sensor::stop_after_s);
  m.sensor.freeze_after_s = n.number(st::sim_sensor::freeze_after_s);
  n.finish();
}

/// [sim.joystick] script: rows [t_s, deadman (0 or 1), one deflection in [-1, 1] per axis], times increasing.
void read_operator_script(Section jt, const ControllerConfig& c, SimulationConfig& m) {
  const auto rows = jt.rows(st::sim_joystick::script, 1, sim::ScriptedJoystick::kMaxKeyframes);
  double last_t = -1.0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    const std::string at = "[" + std::to_string(i) + "]";
    if (r.size() != static_cast<std::size_t>(2 + c.axes))
      jt.fail("script", at + " has " + std::to_string(r.size()) + " entries; expected [t_s, deadman (0 or 1), " +
                            std::to_string(c.axes) + " deflections in [-1, 1]]");
    if (r[0] <= last_t) jt.fail("script", at + " t_s = " + number_text(r[0]) + ": times must increase");
    if (r[1] != 0.0 && r[1] != 1.0) jt.fail("script", at + " deadman = " + number_text(r[1]) + ": allowed 0 or 1");
    last_t = r[0];
    sim::JoystickKeyframe kf;
    kf.t_s = r[0];
    kf.deadman = r[1] == 1.0;
    for (int k = 0; k < c.axes; ++k) {
      const double d = r[static_cast<std::size_t>(2 + k)];
      if (d < -1.0 || d > 1.0)
        jt.fail("script", at + " deflection " + std::to_string(k) + " = " + number_text(d) + ": out of range, allowed [-1, 1]");
      kf.deflection[static_cast<unsigned>(k)] = d;
    }
    m.joystick.push_back(kf);
  }
  jt.finish();
}

void read_faults(Section ft, SimulationConfig& m) {
  m.faults.heartbeat_stop_after_s = ft.number(st::sim_faults::heartbeat_stop_after_s);
  m.faults.emergency_after_s = ft.number(st::sim_faults::emergency_after_s);
  m.faults.not_operational_after_s = ft.number(st::sim_faults::driver_not_operational_after_s);
  m.faults.bus_off_after_s = ft.number(st::sim_faults::bus_off_after_s);
  m.joystick_disconnect_after_s = ft.number(st::sim_faults::joystick_disconnect_after_s);
  m.estimate_non_finite_after_s = ft.number(st::sim_faults::estimate_non_finite_after_s);
  m.sensor.non_finite_after_s = ft.number(st::sim_faults::position_non_finite_after_s);
  m.faults.e2e_rejections_per_s = ft.number(st::sim_faults::e2e_rejections_per_s);
  m.faults.e2e_rejections_after_s = ft.number(st::sim_faults::e2e_rejections_after_s);
  ft.finish();
}

void read_sim(Section s, const ControllerConfig& c, SimulationConfig& m) {
  m.duration_s = s.number(st::sim::duration_s);
  m.substep_s = s.number(st::sim::substep_s, Range::closed(1e-7, c.period_s()));
  m.coil_time_constant_s = s.number(st::sim::coil_time_constant_s);
  m.actuation_error = s.number(st::sim::actuation_error);
  const auto axes = static_cast<std::size_t>(c.axes);
  const auto p0 = s.numbers(st::sim::initial_position_m, axes, axes);
  for (int k = 0; k < c.axes; ++k) m.initial_position_m[k] = p0[static_cast<std::size_t>(k)];
  read_flow(s.table("flow"), c, m);
  read_sensor(s.table("sensor"), c, m);
  if (auto jt = s.optional_table("joystick")) read_operator_script(*jt, c, m);
  if (m.joystick.empty())
    s.fail("joystick", "missing: the simulated operator needs a [sim.joystick] script (the deadman arms the loop)");
  if (auto ft = s.optional_table("faults")) read_faults(*ft, m);
  s.finish();
}

/// Pre-flight of a scenario: what its simulated world makes impossible for the controller it configures,
/// refused by name. Each rule is a fact of the configuration, not a forecast of the run:
/// - the robot starts outside the workspace box: the position is a fault from the first measurement on;
/// - the estimator is told another tracker rate than the tracker has (more than 10 % apart): its
///   prediction, gate and starvation limits are set for frames that do not come;
/// - the tracker's latency exceeds the estimator's max_latency_s: every frame is older than its history
///   can replay, is rejected, and the estimator starves.
void preflight(Section& s, const ControllerConfig& c, const SimulationConfig& m) {
  for (int k = 0; k < c.axes; ++k) {
    const double p = m.initial_position_m[k], lo = c.supervisor.workspace_min_m[k], hi = c.supervisor.workspace_max_m[k];
    if (p < lo || p > hi)
      s.fail("initial_position_m", "= [" + std::to_string(k) + "] " + number_text(p) + ": outside the workspace [" +
                                       number_text(lo) + ", " + number_text(hi) +
                                       "] (supervisor.workspace_min_m, workspace_max_m): the run could never arm");
  }
  if (c.estimator != EstimatorKind::kKalman) return;
  Section sensor = s.table("sensor");
  const double told = c.kalman.measurement_rate_hz, has = m.sensor.rate_hz;
  if (std::abs(has - told) > 0.1 * told)
    sensor.fail("rate_hz", "= " + number_text(has) + " Hz but estimator.measurement_rate_hz = " + number_text(told) +
                               " Hz: the estimator must be told the tracker's rate (within 10 %; it accepts 20..200 Hz)");
  if (m.sensor.latency_s > c.kalman.max_latency_s)
    sensor.fail("latency_s", "= " + number_text(m.sensor.latency_s) + " s exceeds estimator.max_latency_s = " +
                                 number_text(c.kalman.max_latency_s) +
                                 " s: every frame would be older than the estimator can replay, and it would starve");
}

}  // namespace

SectionReader sim_section_reader(Scenario& out) {
  return {"sim", [&out](std::optional<Section> s, const ControllerConfig& c) {
            out.has_sim = s.has_value();
            if (s) {
              read_sim(*s, c, out.sim);
              preflight(*s, c, out.sim);
            }
            if (c.hal == HalKind::kSim && !s)
              throw ConfigError(c.file + ": missing required key sim: the simulated HAL (hal.kind = \"sim\") "
                                "needs a [sim] section");
            if (c.joystick.present && c.joystick.source == JoystickSource::kScripted && out.sim.joystick.empty())
              throw ConfigError(c.joystick.source_where +
                                ": joystick.source = \"scripted\": needs a [sim.joystick] script to play the operator");
          }};
}

Scenario load_scenario(const std::string& path, const ConfigOverrides& overrides, std::vector<SectionReader> extra) {
  Scenario sc;
  // [sim] first, then the caller's readers. [bench] describes the emulated bench's hardware
  // (bench/bench_config.hpp): ema-bench-sim reads and validates it from the same file; to everyone else it
  // is no concern.
  const bool bench_read = std::any_of(extra.begin(), extra.end(), [](const SectionReader& r) { return r.name == "bench"; });
  std::vector<SectionReader> readers;
  readers.reserve(extra.size() + 2);
  readers.push_back(sim_section_reader(sc));
  for (SectionReader& r : extra) readers.push_back(std::move(r));
  if (!bench_read) readers.push_back({"bench", [](std::optional<Section>, const ControllerConfig&) {}});
  static_cast<ControllerConfig&>(sc) = load_config(path, overrides, readers);
  return sc;
}

}  // namespace ema::firmware
