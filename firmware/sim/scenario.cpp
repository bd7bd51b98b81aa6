#include "firmware/sim/scenario.hpp"

#include "control/authority.hpp"
#include "control/estimation/health_limits.hpp"
#include "firmware/sim/sim_settings.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ema::firmware {
namespace {

namespace st = settings;

/// Three significant digits, for figures that are estimates or derived.
std::string short_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

/// The heart rate's drift and variability (control/flow.hpp), with the rate of every beat of the run within
/// [kMinHeartRateHz, kMaxHeartRateHz]: the nominal rate is linear, so its extremes over the run are at t = 0
/// and t = duration_s, and a beat's rate lies within f_n / (1 + 2 eps) .. f_n / (1 - 2 eps).
void read_heart_rate(Section& f, SimulationConfig& m) {
  control::FlowProfile& p = m.flow;
  p.rate_drift_hz_per_s = f.number(st::sim_flow::rate_drift_hz_per_s);
  p.beat_variability = f.number(st::sim_flow::beat_variability);
  p.beat_seed = static_cast<std::uint64_t>(f.integer(st::sim_flow::beat_seed));
  const double f0 = p.pulse_frequency_hz, f_end = f0 + p.rate_drift_hz_per_s * m.duration_s;
  if (f_end < control::kMinHeartRateHz || f_end > control::kMaxHeartRateHz)
    f.fail(st::sim_flow::rate_drift_hz_per_s,
           "= " + number_text(p.rate_drift_hz_per_s) + " Hz/s: from pulse_frequency_hz = " + number_text(f0) +
               " Hz the heart rate reaches " + short_text(f_end) + " Hz at sim.duration_s = " +
               number_text(m.duration_s) + " s, outside the allowed [" + number_text(control::kMinHeartRateHz) +
               ", " + number_text(control::kMaxHeartRateHz) + "] Hz");
  const double eps = p.beat_variability;
  const double fastest = std::max(f0, f_end) / (1.0 - 2.0 * eps), slowest = std::min(f0, f_end) / (1.0 + 2.0 * eps);
  if (fastest > control::kMaxHeartRateHz || slowest < control::kMinHeartRateHz)
    f.fail(st::sim_flow::beat_variability,
           "= " + number_text(eps) + ": beats of the run would range over " + short_text(slowest) + " .. " +
               short_text(fastest) + " Hz (the nominal " + number_text(std::min(f0, f_end)) + " .. " +
               number_text(std::max(f0, f_end)) + " Hz over 1 + 2 x beat_variability .. 1 - 2 x beat_variability), "
               "outside the allowed [" + number_text(control::kMinHeartRateHz) + ", " +
               number_text(control::kMaxHeartRateHz) + "] Hz");
}

/// The harmonics' amplitudes and phases; phases only with amplitudes, one for each.
void read_harmonics(Section& f, control::FlowProfile& p) {
  const auto max = static_cast<std::size_t>(control::kMaxFlowHarmonics);
  const bool amplitudes_given = f.has(st::sim_flow::harmonics);
  const std::vector<double> a = f.numbers(st::sim_flow::harmonics, 0, max);
  const std::vector<double> phases = f.numbers(st::sim_flow::harmonic_phases_rad, 0, max);
  if (f.has(st::sim_flow::harmonic_phases_rad) && (!amplitudes_given || phases.size() != a.size()))
    f.fail(st::sim_flow::harmonic_phases_rad,
           "has " + std::to_string(phases.size()) + " entries: expected one per entry of sim.flow.harmonics (" +
               (amplitudes_given ? std::to_string(a.size()) + " given" : std::string("not given")) + ")");
  for (std::size_t i = 0; i < a.size(); ++i) p.harmonic_amplitude[i] = a[i];
  for (std::size_t i = 0; i < phases.size(); ++i) p.harmonic_phase_rad[i] = phases[i];
}

void read_flow(Section f, const ControllerConfig& c, SimulationConfig& m) {
  const std::string profile = f.choice(st::sim_flow::profile);
  m.flow.kind = profile == "constant" ? control::FlowKind::kConstant
                : profile == "eq29"   ? control::FlowKind::kPulsatile
                                      : control::FlowKind::kPulsatileHalved;
  m.flow.mean_mps = f.number(st::sim_flow::mean_mps);
  m.flow.pulse_amplitude = f.number(st::sim_flow::pulse_amplitude);
  m.flow.pulse_frequency_hz = f.number(st::sim_flow::pulse_frequency_hz);
  m.flow.halve_after_s = f.number(st::sim_flow::halve_after_s);
  read_heart_rate(f, m);
  read_harmonics(f, m.flow);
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
  // RK4 steps of 1 ms, or of the loop period if shorter (docs/physics.md, "Integration step").
  m.substep_s = s.has(st::sim::substep_s) ? s.number(st::sim::substep_s, Range::closed(1e-7, c.period_s()))
                                          : std::min(kDefaultSubstepS, c.period_s());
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
/// refused by name, and what it makes merely worse, as named warnings. Each rule is a fact of the
/// configuration, judged by the estimator's own health limits (control/estimation/health_limits.hpp, the
/// rule the configuration derives them by; docs/physics.md, "Estimator health limits"):
/// - the robot starts outside the workspace box, or a waypoint lies outside it: a position fault;
/// - the tracker's latency exceeds what the estimator's history replays (max_latency_s plus two frame
///   periods): every frame is rejected, and the estimator starves (beyond max_latency_s alone: a warning);
/// - the tracker's period plus its latency reaches the starvation window: each frame's capture instant is
///   already that old when the next one arrives, so a healthy tracker reads as starved;
/// - the reset prior spreads past the divergence limit before the tracker's second frame;
/// - the tracker's noise is so far above the estimator's measurement_sigma_m that gated frames in a row,
///   which the estimator calls divergence, are expected within the run (a warning within the hour);
/// - the estimator is told another rate than the tracker has (more than 10 % apart) but the limits above
///   hold: a warning, the limits are set for frames at the told rate.
void preflight(Section& s, const ControllerConfig& c, const SimulationConfig& m, std::vector<std::string>& warnings) {
  const auto workspace_text = [&c](int k) {
    return "[" + number_text(c.supervisor.workspace_min_m[k]) + ", " + number_text(c.supervisor.workspace_max_m[k]) +
           "] (supervisor.workspace_min_m, workspace_max_m)";
  };
  const auto outside = [&c](int k, double p) {
    return p < c.supervisor.workspace_min_m[k] || p > c.supervisor.workspace_max_m[k];
  };
  for (int k = 0; k < c.axes; ++k) {
    if (outside(k, m.initial_position_m[k]))
      s.fail("initial_position_m", "= [" + std::to_string(k) + "] " + number_text(m.initial_position_m[k]) +
                                       ": outside the workspace " + workspace_text(k) + ": the run could never arm");
  }
  for (std::size_t i = 0; i < c.waypoints.size(); ++i) {
    for (int k = 0; k < c.axes; ++k) {
      const double p = c.waypoints[i].position_m[k];
      if (outside(k, p))
        throw ConfigError(c.file + ": reference.waypoints[" + std::to_string(i) + "] axis " + std::to_string(k) +
                          " = " + number_text(p) + " m: outside the workspace " + workspace_text(k) +
                          ": following it would end in a position fault");
    }
  }
  // The flow's peak needs a5 u = -drag(-v_f) to hold (docs/physics.md section 4); beyond the reachable
  // gradient the robot is carried downstream: not a fault by itself, so a warning.
  const double peak_mps = m.flow.peak_mps();
  const double hold_tpm = std::abs(control::feedforward_gradient_tpm(c.plant, 0.0, 0.0, peak_mps));
  if (hold_tpm > c.reachable_gradient_tpm)
    warnings.push_back(s.where("flow") + ": the peak flow " + short_text(peak_mps) + " m/s needs " +
                       short_text(hold_tpm) + " T/m to hold the robot, beyond the reachable " +
                       short_text(c.reachable_gradient_tpm) +
                       " T/m: it will be carried downstream (the verdict at best \"authority lost\")");
  if (c.estimator != EstimatorKind::kKalman) return;
  const auto& k = c.kalman;
  Section sensor = s.table("sensor");
  const double rate_hz = m.sensor.rate_hz, latency_s = m.sensor.latency_s;
  // The history holds history_capacity cycles; validate() needs latency x loop rate + 2 of them (the
  // capture instant, one cycle, the head), so a frame older than that cannot be replayed and is rejected.
  const double replay_s = (k.history_capacity - 2) / k.loop_rate_hz;
  if (latency_s > replay_s)
    sensor.fail("latency_s", "= " + number_text(latency_s) + " s exceeds the " + number_text(replay_s) +
                                 " s the estimator's history replays (estimator.max_latency_s = " +
                                 number_text(k.max_latency_s) +
                                 " s plus two frame periods): every frame would be rejected, and it would starve");
  if (latency_s > k.max_latency_s)
    warnings.push_back(sensor.where("latency_s") + " = " + number_text(latency_s) +
                       " s exceeds estimator.max_latency_s = " + number_text(k.max_latency_s) +
                       " s: within the history's margin, but the limits are set for the declared latency");
  const double gap_s = 1.0 / rate_hz + latency_s;
  const double starvation_s = k.starvation_periods / k.measurement_rate_hz;
  if (gap_s >= starvation_s)
    sensor.fail("rate_hz", "= " + number_text(rate_hz) + " Hz with latency_s = " + number_text(latency_s) +
                               " s: a frame's capture instant is " + number_text(gap_s) +
                               " s old when the next arrives, not within estimator.starvation_s = " +
                               number_text(starvation_s) + " s (derived from estimator.measurement_rate_hz = " +
                               number_text(k.measurement_rate_hz) + " Hz unless set): the estimator would starve");
  const double spread_m = control::estimation::prior_position_sigma_m(k, gap_s);
  if (spread_m >= k.max_position_sigma_m)
    sensor.fail("rate_hz", "= " + number_text(rate_hz) + " Hz with latency_s = " + number_text(latency_s) +
                               " s: before the second frame the estimator's prior spreads to " + number_text(spread_m) +
                               " m, beyond estimator.max_position_sigma_m = " + number_text(k.max_position_sigma_m) +
                               " m: it would be called diverged at once");
  if (m.sensor.noise_sigma_m > k.measurement_sigma_m) {
    const double p = control::estimation::outlier_probability(k, m.sensor.noise_sigma_m);
    const double t_s = control::estimation::expected_time_to_false_divergence_s(k, rate_hz, p);
    const std::string what = "= " + number_text(m.sensor.noise_sigma_m) + " m against estimator.measurement_sigma_m = " +
                             number_text(k.measurement_sigma_m) + " m: " + short_text(100.0 * p) +
                             " % of frames fall outside the gate, and " + std::to_string(k.max_consecutive_outliers) +
                             " in a row (divergence) are expected within about " + short_text(t_s) + " s";
    if (t_s < m.duration_s) sensor.fail("noise_sigma_m", what + ", within the run");
    if (t_s < 3600.0) warnings.push_back(sensor.where("noise_sigma_m") + " " + what);
  }
  if (std::abs(rate_hz - k.measurement_rate_hz) > 0.1 * k.measurement_rate_hz)
    warnings.push_back(sensor.where("rate_hz") + " = " + number_text(rate_hz) +
                       " Hz but estimator.measurement_rate_hz = " + number_text(k.measurement_rate_hz) +
                       " Hz: the estimator's limits are set for the told rate; tell it the tracker's");
}

}  // namespace

SectionReader sim_section_reader(Scenario& out) {
  return {"sim", [&out](std::optional<Section> s, const ControllerConfig& c) {
            out.has_sim = s.has_value();
            if (s) {
              read_sim(*s, c, out.sim);
              preflight(*s, c, out.sim, out.preflight_warnings);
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
