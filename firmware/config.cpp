#include "firmware/config.hpp"

#include "control/allocation.hpp"
#include "control/authority.hpp"
#include "control/gradient_cap.hpp"
#include "firmware/config_reader.hpp"

#include <cmath>
#include <sstream>

namespace ema::firmware {
namespace {

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

void read_plant(Section s, ControllerConfig& c) {
  auto& p = c.physical;
  p.radius_m = s.number("radius_m", Range{1e-7, 1e-2, false, false});
  p.fluid_density_kg_m3 = s.number("fluid_density_kg_m3", Range{100.0, 1e5, false, false});
  p.viscosity_pa_s = s.number("viscosity_pa_s", Range{1e-5, 10.0, false, false});
  p.robot_density_kg_m3 = s.number("robot_density_kg_m3", Range{100.0, 1e5, false, false});
  p.magnetization_a_m = s.number("magnetization_a_m", Range{1.0, 1e8, false, false});
  s.finish();
  c.plant = control::coefficients(p);
}

void read_tuning(Section s, ControllerConfig& c, const ConfigOverrides& o) {
  c.tuning.g1_s = s.number("g1_s", Range{0.0, 10.0, true, false});
  c.tuning.g2_s = s.number("g2_s", Range{0.0, 10.0, true, false});
  c.tuning.tau_s = s.number("tau_s", Range{0.0, 100.0, true, false});
  const std::string rule = s.choice_or("integral_rule", "imc", {"imc", "paper"});
  c.tuning.rule = rule == "imc" ? control::IntegralRule::kImc : control::IntegralRule::kPaperLiteral;
  c.anti_windup = s.boolean_or("anti_windup", true);
  const bool allow_unstable = s.boolean_or("allow_unstable", false) || o.allow_unstable;
  c.gains = control::derive_gains(c.tuning);
  c.stability = control::check_stability(c.gains);
  if (!c.stability.stable && !allow_unstable)
    s.fail("integral_rule", "= \"" + rule + "\" with tuning.g1_s = " + num(c.tuning.g1_s) + ", tuning.g2_s = " +
                                num(c.tuning.g2_s) + ", tuning.tau_s = " + num(c.tuning.tau_s) + ": " +
                                c.stability.message +
                                "; refused (set tuning.allow_unstable = true or pass --allow-unstable to run it anyway)");
  s.finish();
}

void read_limits(Section s, ControllerConfig& c) {
  c.cap_tpm = s.number("gradient_cap_tpm", Range{0.0, control::kMaxGradientTPerM, true, false});
  c.max_relative_speed_mps = control::max_relative_speed_mps(c.plant, c.cap_tpm);
  c.shaper.max_speed_mps = s.number("max_speed_mps", Range{0.0, c.max_relative_speed_mps, true, false});
  // The reference may not ask for more acceleration than the cap gives with no drag at all (a5 * cap).
  c.shaper.max_accel_mps2 = s.number("max_accel_mps2", Range{0.0, c.plant.a5 * c.cap_tpm, true, false});
  s.finish();
}

void read_coils(Section s, ControllerConfig& c) {
  const auto rows = s.rows("actuation_tpm_per_a", static_cast<std::size_t>(c.axes), static_cast<std::size_t>(c.axes));
  const std::size_t coils = rows[0].size();
  if (coils < 1 || coils > static_cast<std::size_t>(control::kMaxCoils))
    s.fail("actuation_tpm_per_a", "has " + std::to_string(coils) + " columns (coils), allowed 1.." +
                                      std::to_string(control::kMaxCoils));
  c.actuation = control::ActuationMatrix::Zero(c.axes, static_cast<int>(coils));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].size() != coils)
      s.fail("actuation_tpm_per_a", "row " + std::to_string(i) + " has " + std::to_string(rows[i].size()) +
                                        " entries, row 0 has " + std::to_string(coils) + "; rows must match");
    for (std::size_t j = 0; j < coils; ++j) c.actuation(static_cast<int>(i), static_cast<int>(j)) = rows[i][j];
  }
  const auto limits = s.numbers("current_limit_a", Range{0.0, 100.0, true, false}, coils, coils);
  c.current_limit_a = control::CoilVector::Zero(static_cast<int>(coils));
  for (std::size_t j = 0; j < coils; ++j) c.current_limit_a[static_cast<int>(j)] = limits[j];
  c.max_condition = s.number_or("max_condition", 1e3, Range{1.0, 1e6, false, false});
  if (auto err = control::Allocator::validate(c.actuation, c.current_limit_a, c.max_condition))
    s.fail("actuation_tpm_per_a", ": " + *err);
  s.finish();
}

void read_estimator(Section s, ControllerConfig& c) {
  const std::string kind = s.choice("kind", {"kalman", "observer", "truth"});
  c.estimator = kind == "kalman" ? EstimatorKind::kKalman
                : kind == "truth" ? EstimatorKind::kTruth
                                  : EstimatorKind::kObserver;
  const std::string flow = s.choice_or("flow", "estimate", {"estimate", "zero", "known"});
  c.flow_knowledge = flow == "estimate" ? FlowKnowledge::kEstimate
                     : flow == "zero"   ? FlowKnowledge::kZero
                                        : FlowKnowledge::kKnown;
  if (c.flow_knowledge == FlowKnowledge::kKnown && c.estimator != EstimatorKind::kTruth)
    s.fail("flow", "= \"known\": only the simulation's truth estimator can know the flow (estimator.kind = \"truth\")");
  const double starvation_s = s.number_or("starvation_s", 0.05, Range{0.0, 10.0, true, false});

  // The simple observer (estimator.kind = "observer").
  c.observer.plant = c.plant;
  c.observer.axes = c.axes;
  c.observer.position_gain = s.number_or("position_gain", 0.5, Range{0.0, 1.0, true, false});
  c.observer.velocity_gain = s.number_or("velocity_gain", 0.1, Range{0.0, 2.0, true, true});
  c.observer.starvation_s = starvation_s;
  c.observer.estimate_flow = c.flow_knowledge == FlowKnowledge::kEstimate;

  // The latency-compensating Kalman filter (estimator.kind = "kalman"): what the tracker delivers.
  auto& k = c.kalman;
  k.axes = c.axes;
  k.plant = c.plant;
  k.loop_rate_hz = c.rate_hz;
  k.measurement_rate_hz = s.number_or("measurement_rate_hz", 100.0, Range{20.0, 200.0, false, false});
  k.measurement_sigma_m = s.number_or("measurement_sigma_m", 10e-6, Range{1e-7, 1e-3, false, false});
  k.max_latency_s = s.number_or("max_latency_s", 0.030, Range{0.0, 0.1, false, false});
  k.heart_rate_hz = s.number_or("heart_rate_hz", 1.0, Range{0.3, 4.0, false, false});
  k.flow_axis = s.integer_or("flow_axis", -1, -1, c.axes - 1);
  const std::string model = s.choice_or("flow_model", "periodic", {"periodic", "random_walk"});
  k.flow_model = c.flow_knowledge == FlowKnowledge::kZero ? control::estimation::FlowModel::kZero
                 : model == "periodic"                   ? control::estimation::FlowModel::kPeriodic
                                                         : control::estimation::FlowModel::kRandomWalk;
  // History: the largest latency plus one measurement period and a margin, in loop cycles.
  k.history_capacity = std::min(control::estimation::kMaxHistory,
                                static_cast<int>(std::ceil((k.max_latency_s + 2.0 / k.measurement_rate_hz) * c.rate_hz)) + 4);
  k.starvation_periods = starvation_s * k.measurement_rate_hz;
  // Process noise of the filter (one-sided PSDs) and its gates, for benches whose plant departs from the model.
  k.accel_noise_psd = s.number_or("accel_noise_psd", k.accel_noise_psd, Range{1e-14, 1.0, false, false});
  k.flow_mean_noise_psd = s.number_or("flow_mean_noise_psd", k.flow_mean_noise_psd, Range{1e-16, 1.0, false, false});
  k.flow_pulse_noise_psd = s.number_or("flow_pulse_noise_psd", k.flow_pulse_noise_psd, Range{1e-16, 1.0, false, false});
  k.gate_nis = s.number_or("gate_nis", k.gate_nis, Range{0.0, 1e3, false, false});
  k.max_position_sigma_m = s.number_or("max_position_sigma_m", k.max_position_sigma_m, Range{1e-6, 1.0, false, false});
  if (c.estimator == EstimatorKind::kKalman) {
    if (auto err = k.validate()) s.fail("kind", "= \"kalman\": " + err->message());
  }
  s.finish();
}

void read_reference(Section s, ControllerConfig& c) {
  const std::string mode = s.choice("mode", {"joystick", "waypoints"});
  c.reference_mode = mode == "joystick" ? ReferenceMode::kJoystick : ReferenceMode::kWaypoints;
  if (c.reference_mode == ReferenceMode::kWaypoints) {
    const auto rows = s.rows("waypoints", 1, kMaxWaypoints);
    double last_t = -1.0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto& r = rows[i];
      if (r.size() != static_cast<std::size_t>(1 + c.axes))
        s.fail("waypoints", "[" + std::to_string(i) + "] has " + std::to_string(r.size()) + " entries; expected [t_s, " +
                                std::to_string(c.axes) + " positions in m]");
      if (r[0] <= last_t)
        s.fail("waypoints", "[" + std::to_string(i) + "] t_s = " + num(r[0]) + ": times must increase");
      last_t = r[0];
      Waypoint w;
      w.t_s = r[0];
      for (int k = 0; k < c.axes; ++k) w.position_m[k] = r[static_cast<std::size_t>(1 + k)];
      c.waypoints.push_back(w);
    }
  }
  s.finish();
}

}  // namespace

ControllerConfig load_config(const std::string& path, const ConfigOverrides& overrides,
                             const std::vector<SectionReader>& extra) {
  const toml::table root_table = load_toml_with_includes(path);
  Section root(root_table, "", path);
  ControllerConfig c;
  c.file = path;

  if (auto sc = root.optional_table("scenario")) {
    c.name = sc->string_or("name", "");
    c.description = sc->string_or("description", "");
    sc->finish();
  }
  {
    Section s = root.table("loop");
    c.rate_hz = s.number("rate_hz", Range{10.0, 20000.0, false, false});
    s.finish();
  }
  {
    Section s = root.table("axes");
    c.axes = s.integer("count", 1, control::kMaxAxes);
    s.finish();
  }
  read_plant(root.table("plant"), c);
  read_tuning(root.table("tuning"), c, overrides);
  read_limits(root.table("limits"), c);
  read_coils(root.table("coils"), c);
  read_estimator(root.table("estimator"), c);
  read_reference(root.table("reference"), c);
  {
    Section s = root.table("hal");
    c.hal = s.choice("kind", {"sim", "can"}) == "sim" ? HalKind::kSim : HalKind::kCan;
    s.finish();
  }
  if (c.estimator == EstimatorKind::kTruth && c.hal != HalKind::kSim)
    root.fail("estimator", "kind = \"truth\" exists only in simulation (hal.kind = \"sim\")");
  read_control_law(root.optional_table("control"), c);
  read_supervisor(root.optional_table("supervisor"), c);
  read_runtime(root.optional_table("runtime"), c);
  read_can(root.optional_table("can"), c);
  if (c.hal == HalKind::kCan && !c.can.present)
    root.fail("can", "missing: hal.kind = \"can\" needs a [can] section");
  read_joystick(root.optional_table("joystick"), c);
  if (c.hal == HalKind::kCan && !c.joystick.present)
    root.fail("joystick", "missing: hal.kind = \"can\" needs a [joystick] section (source = \"evdev\" for the "
                          "operator's device, or \"scripted\" to play [sim.joystick] on a test bench)");
  for (const SectionReader& r : extra) r.read(root.optional_table(r.name), c);
  root.finish();
  return c;
}

}  // namespace ema::firmware
