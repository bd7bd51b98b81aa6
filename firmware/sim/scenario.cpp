#include "firmware/sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace ema::firmware {
namespace {

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

void read_sim(Section s, const ControllerConfig& c, SimulationConfig& m) {
  m.duration_s = s.number("duration_s", Range{0.0, 3600.0, true, false});
  m.substep_s = s.number_or("substep_s", 1e-4, Range{1e-7, c.period_s(), false, false});
  m.coil_time_constant_s = s.number_or("coil_time_constant_s", 0.0, Range{0.0, 1.0, false, false});
  m.actuation_error = s.number_or("actuation_error", 0.0, Range{-0.5, 0.5, false, false});
  const auto p0 = s.numbers("initial_position_m", Range{-1.0, 1.0, false, false}, static_cast<std::size_t>(c.axes),
                            static_cast<std::size_t>(c.axes));
  for (int k = 0; k < c.axes; ++k) m.initial_position_m[k] = p0[static_cast<std::size_t>(k)];

  Section f = s.table("flow");
  const std::string profile = f.choice("profile", {"constant", "eq29", "eq30"});
  m.flow.kind = profile == "constant" ? control::FlowKind::kConstant
                : profile == "eq29"   ? control::FlowKind::kPulsatile
                                      : control::FlowKind::kPulsatileHalved;
  m.flow.mean_mps = f.number("mean_mps", Range{-1.0, 1.0, false, false});
  m.flow.pulse_amplitude = f.number_or("pulse_amplitude", 1.15, Range{0.0, 10.0, false, false});
  m.flow.pulse_frequency_hz = f.number_or("pulse_frequency_hz", 1.0, Range{0.0, 10.0, true, false});
  m.flow.halve_after_s = f.number_or("halve_after_s", 12.0, Range{0.0, 3600.0, false, false});
  m.flow_axis = f.integer_or("axis", 0, 0, c.axes - 1);
  f.finish();

  Section n = s.table("sensor");
  m.sensor.axes = c.axes;
  m.sensor.rate_hz = n.number("rate_hz", Range{1.0, 10000.0, false, false});
  m.sensor.latency_s = n.number("latency_s", Range{0.0, 1.0, false, false});
  m.sensor.noise_sigma_m = n.number("noise_sigma_m", Range{0.0, 1e-2, false, false});
  m.sensor.seed = static_cast<std::uint64_t>(n.integer_or("seed", 1, 0, 1 << 30));
  m.sensor.stop_after_s = n.number_or("stop_after_s", INFINITY, Range::at_least(0.0));
  m.sensor.freeze_after_s = n.number_or("freeze_after_s", INFINITY, Range::at_least(0.0));
  n.finish();

  if (auto jt = s.optional_table("joystick")) {
    const auto rows = jt->rows("script", 1, sim::ScriptedJoystick::kMaxKeyframes);
    double last_t = -1.0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto& r = rows[i];
      const std::string at = "[" + std::to_string(i) + "]";
      if (r.size() != static_cast<std::size_t>(2 + c.axes))
        jt->fail("script", at + " has " + std::to_string(r.size()) + " entries; expected [t_s, deadman (0 or 1), " +
                               std::to_string(c.axes) + " deflections in [-1, 1]]");
      if (r[0] <= last_t) jt->fail("script", at + " t_s = " + num(r[0]) + ": times must increase");
      if (r[1] != 0.0 && r[1] != 1.0) jt->fail("script", at + " deadman = " + num(r[1]) + ": allowed 0 or 1");
      last_t = r[0];
      sim::JoystickKeyframe kf;
      kf.t_s = r[0];
      kf.deadman = r[1] == 1.0;
      for (int k = 0; k < c.axes; ++k) {
        const double d = r[static_cast<std::size_t>(2 + k)];
        if (d < -1.0 || d > 1.0)
          jt->fail("script", at + " deflection " + std::to_string(k) + " = " + num(d) + ": out of range, allowed [-1, 1]");
        kf.deflection[static_cast<unsigned>(k)] = d;
      }
      m.joystick.push_back(kf);
    }
    jt->finish();
  }
  if (m.joystick.empty())
    s.fail("joystick", "missing: the simulated operator needs a [sim.joystick] script (the deadman arms the loop)");

  if (auto ft = s.optional_table("faults")) {
    m.faults.heartbeat_stop_after_s = ft->number_or("heartbeat_stop_after_s", INFINITY, Range::at_least(0.0));
    m.faults.emergency_after_s = ft->number_or("emergency_after_s", INFINITY, Range::at_least(0.0));
    m.faults.not_operational_after_s = ft->number_or("driver_not_operational_after_s", INFINITY, Range::at_least(0.0));
    m.faults.bus_off_after_s = ft->number_or("bus_off_after_s", INFINITY, Range::at_least(0.0));
    m.joystick_disconnect_after_s = ft->number_or("joystick_disconnect_after_s", INFINITY, Range::at_least(0.0));
    m.estimate_non_finite_after_s = ft->number_or("estimate_non_finite_after_s", INFINITY, Range::at_least(0.0));
    m.sensor.non_finite_after_s = ft->number_or("position_non_finite_after_s", INFINITY, Range::at_least(0.0));
    m.faults.e2e_rejections_per_s = ft->number_or("e2e_rejections_per_s", 0.0, Range{0.0, 1e5, false, false});
    m.faults.e2e_rejections_after_s = ft->number_or("e2e_rejections_after_s", 0.0, Range::at_least(0.0));
    ft->finish();
  }
  s.finish();
}

}  // namespace

SectionReader sim_section_reader(Scenario& out) {
  return {"sim", [&out](std::optional<Section> s, const ControllerConfig& c) {
            out.has_sim = s.has_value();
            if (s) read_sim(*s, c, out.sim);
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
  extra.insert(extra.begin(), sim_section_reader(sc));
  // [bench] describes the emulated bench's hardware (bench/bench_config.hpp): ema-bench-sim reads and
  // validates it from the same file; to everyone else it is no concern.
  const bool bench_read = std::any_of(extra.begin(), extra.end(), [](const SectionReader& r) { return r.name == "bench"; });
  if (!bench_read) extra.push_back({"bench", [](std::optional<Section>, const ControllerConfig&) {}});
  static_cast<ControllerConfig&>(sc) = load_config(path, overrides, extra);
  return sc;
}

}  // namespace ema::firmware
