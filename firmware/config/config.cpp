#include "firmware/config/config.hpp"

#include "control/allocation.hpp"
#include "control/authority.hpp"
#include "control/estimation/health_limits.hpp"
#include "control/gradient_cap.hpp"
#include "firmware/config/config_reader.hpp"
#include "firmware/config/settings.hpp"

#include <cmath>
#include <cstdio>

namespace ema::firmware {
namespace {

namespace st = settings;

void read_plant(Section s, ControllerConfig& c) {
  auto& p = c.physical;
  p.radius_m = s.number(st::plant::radius_m);
  p.fluid_density_kg_m3 = s.number(st::plant::fluid_density_kg_m3);
  p.viscosity_pa_s = s.number(st::plant::viscosity_pa_s);
  p.robot_density_kg_m3 = s.number(st::plant::robot_density_kg_m3);
  p.magnetization_a_m = s.number(st::plant::magnetization_a_m);
  s.finish();
  c.plant = control::coefficients(p);
}

void read_tuning(Section s, ControllerConfig& c, const ConfigOverrides& o) {
  c.tuning.g1_s = s.number(st::tuning::g1_s);
  c.tuning.g2_s = s.number(st::tuning::g2_s);
  c.tuning.tau_s = s.number(st::tuning::tau_s);
  const std::string rule = s.choice(st::tuning::integral_rule);
  c.tuning.rule = rule == "imc" ? control::IntegralRule::kImc : control::IntegralRule::kPaperLiteral;
  c.anti_windup = s.boolean(st::tuning::anti_windup);
  const bool allow_unstable = s.boolean(st::tuning::allow_unstable) || o.allow_unstable;
  c.gains = control::derive_gains(c.tuning);
  c.stability = control::check_stability(c.gains);
  if (!c.stability.stable && !allow_unstable)
    s.fail("integral_rule", "= \"" + rule + "\" with tuning.g1_s = " + number_text(c.tuning.g1_s) + ", tuning.g2_s = " +
                                number_text(c.tuning.g2_s) + ", tuning.tau_s = " + number_text(c.tuning.tau_s) + ": " +
                                c.stability.message +
                                "; refused (set tuning.allow_unstable = true or pass --allow-unstable to run it anyway)");
  s.finish();
}

void read_coils(Section s, ControllerConfig& c) {
  const auto rows = s.rows(st::coils::actuation_tpm_per_a, static_cast<std::size_t>(c.axes), static_cast<std::size_t>(c.axes));
  const std::size_t n = rows[0].size();  // coils
  if (n < 1 || n > static_cast<std::size_t>(control::kMaxCoils))
    s.fail("actuation_tpm_per_a", "has " + std::to_string(n) + " columns (coils), allowed 1.." +
                                      std::to_string(control::kMaxCoils));
  c.actuation = control::ActuationMatrix::Zero(c.axes, static_cast<int>(n));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].size() != n)
      s.fail("actuation_tpm_per_a", "row " + std::to_string(i) + " has " + std::to_string(rows[i].size()) +
                                        " entries, row 0 has " + std::to_string(n) + "; rows must match");
    for (std::size_t j = 0; j < n; ++j) c.actuation(static_cast<int>(i), static_cast<int>(j)) = rows[i][j];
  }
  const auto limit_a = s.numbers(st::coils::current_limit_a, n, n);
  c.current_limit_a = control::CoilVector::Zero(static_cast<int>(n));
  for (std::size_t j = 0; j < n; ++j) c.current_limit_a[static_cast<int>(j)] = limit_a[j];
  c.max_condition = s.number(st::coils::max_condition);
  if (auto err = control::Allocator::validate(c.actuation, c.current_limit_a, c.max_condition))
    s.fail("actuation_tpm_per_a", ": " + *err);
  s.finish();
}

/// Why the limits' ranges lie below what the cap gives: empty where the cap sets them. The reach is
/// derived through the SVD (0.1 A / 200 A per T/m comes out a few ulp off 5e-4), so it is shown to six
/// digits; the configured limit and cap are shown as given.
std::string reach_text(const ControllerConfig& c) {
  const control::GradientReach& r = c.reachable;
  char reach[32];
  if (r.worst.current_limited() && r.any_direction_tpm >= r.worst.gradient_tpm) {
    const int j = r.worst.binding_coil;
    std::snprintf(reach, sizeof reach, "%.6g", r.worst.gradient_tpm);
    return "the coils' current limits reach only " + std::string(reach) + " T/m along axis " +
           std::to_string(r.worst_axis) + " (coil " + std::to_string(j) + " at its " +
           number_text(c.current_limit_a[j]) + " A limit; cap " + number_text(c.gradient_cap_tpm) + " T/m)";
  }
  if (r.any_direction_tpm < c.gradient_cap_tpm) {
    // The reference moves in any direction (the shaper limits the vector), so a diagonal the coils reach
    // less far than every axis sets the authority.
    std::snprintf(reach, sizeof reach, "%.6g", r.any_direction_tpm);
    return "the coils' current limits reach only " + std::string(reach) +
           " T/m in the worst direction, diagonals included (cap " + number_text(c.gradient_cap_tpm) + " T/m)";
  }
  return "";
}

/// Needs [coils] read: the authority is that of the gradient the coils reach, at most the cap.
void read_limits(Section s, ControllerConfig& c) {
  c.gradient_cap_tpm = s.number(st::limits::gradient_cap_tpm);
  c.reachable = control::reachable_gradient(c.actuation, c.current_limit_a, c.gradient_cap_tpm);
  // The reference shaper limits the velocity and acceleration vectors, in whatever direction they point:
  // the authority is that of the direction the coils reach least far (control/authority.hpp).
  c.reachable_gradient_tpm = c.reachable.any_direction_tpm;
  c.max_relative_speed_mps = control::max_relative_speed_mps(c.plant, c.reachable_gradient_tpm);
  const std::string why = reach_text(c);
  c.shaper.max_speed_mps = s.number(st::limits::max_speed_mps, Range::above(0.0, c.max_relative_speed_mps), why);
  // The reference may not ask for more acceleration than the reachable gradient gives with no drag at all
  // (a5 * reachable, a5 * cap where the coils reach further).
  c.shaper.max_accel_mps2 =
      s.number(st::limits::max_accel_mps2, Range::above(0.0, c.plant.a5 * c.reachable_gradient_tpm), why);
  s.finish();
}

/// The estimator's health limits: derived from the declared tracker (control/estimation/health_limits.hpp,
/// the one rule the pre-flight and the comparison tool share) unless set, and a set value that would call a
/// healthy tracker starved or diverged right after the first frame is refused by name.
void read_health_limits(Section& s, ControllerConfig& c) {
  auto& k = c.kalman;
  const double period_s = 1.0 / k.measurement_rate_hz;
  // Placeholders that validate, so that the derivation may run the filter on the rest of the settings.
  k.history_capacity = control::estimation::kMaxHistory;
  k.starvation_periods = 3.0;
  k.max_position_sigma_m = control::estimation::kDefaultMaxPositionSigmaM;
  if (auto err = k.validate()) {
    if (c.estimator == EstimatorKind::kKalman) s.fail(st::estimator::kind.key, "= \"kalman\": " + err->message());
    // Another estimator: only the starvation window applies to it.
    c.observer.starvation_s = s.number_or(st::estimator::starvation_s, 3.0 * period_s + k.max_latency_s);
    return;
  }
  const control::estimation::HealthLimits d = control::estimation::derive_health_limits(k);
  k.history_capacity = d.history_capacity;
  const double starvation_s = s.number_or(st::estimator::starvation_s, d.starvation_s);
  const double first_gap_s = period_s + k.max_latency_s;
  if (starvation_s <= first_gap_s)
    s.fail(st::estimator::starvation_s,
           "= " + number_text(starvation_s) + " s: must exceed one tracker period plus max_latency_s (" +
               number_text(period_s) + " + " + number_text(k.max_latency_s) +
               " s): a healthy tracker's second frame would already count as starvation (derived default " +
               number_text(d.starvation_s) + " s)");
  c.observer.starvation_s = starvation_s;
  k.starvation_periods = starvation_s * k.measurement_rate_hz;
  k.max_position_sigma_m = s.number_or(st::estimator::max_position_sigma_m, d.max_position_sigma_m);
  if (c.estimator == EstimatorKind::kKalman) {
    const double reach_m = d.prior_spread_m;
    if (k.max_position_sigma_m <= reach_m)
      s.fail(st::estimator::max_position_sigma_m,
             "= " + number_text(k.max_position_sigma_m) + " m: the filter's prior alone spreads to " +
                 number_text(reach_m) + " m before a healthy tracker's second frame (" + number_text(first_gap_s) +
                 " s after the first): it would be called diverged at once (derived default " +
                 number_text(d.max_position_sigma_m) + " m)");
  }
}

void read_estimator(Section s, ControllerConfig& c) {
  const std::string kind = s.choice(st::estimator::kind);
  c.estimator = kind == "kalman" ? EstimatorKind::kKalman
                : kind == "truth" ? EstimatorKind::kTruth
                                  : EstimatorKind::kObserver;
  const std::string flow = s.choice(st::estimator::flow);
  c.flow_knowledge = flow == "estimate" ? FlowKnowledge::kEstimate
                     : flow == "zero"   ? FlowKnowledge::kZero
                                        : FlowKnowledge::kKnown;
  if (c.flow_knowledge == FlowKnowledge::kKnown && c.estimator != EstimatorKind::kTruth)
    s.fail("flow", "= \"known\": only the simulation's truth estimator can know the flow (estimator.kind = \"truth\")");

  // The simple observer (estimator.kind = "observer").
  c.observer.plant = c.plant;
  c.observer.axes = c.axes;
  c.observer.position_gain = s.number(st::estimator::position_gain);
  c.observer.velocity_gain = s.number(st::estimator::velocity_gain);
  c.observer.estimate_flow = c.flow_knowledge == FlowKnowledge::kEstimate;

  // The latency-compensating Kalman filter (estimator.kind = "kalman"): what the tracker delivers.
  auto& k = c.kalman;
  k.axes = c.axes;
  k.plant = c.plant;
  k.loop_rate_hz = c.rate_hz;
  k.measurement_rate_hz = s.number(st::estimator::measurement_rate_hz);
  k.measurement_sigma_m = s.number(st::estimator::measurement_sigma_m);
  k.max_latency_s = s.number(st::estimator::max_latency_s);
  // The heart rate: a prior inside the range the tracker may reach.
  k.heart_rate_min_hz = s.number(st::estimator::heart_rate_min_hz);
  k.heart_rate_max_hz = s.number(st::estimator::heart_rate_max_hz, Range::closed(k.heart_rate_min_hz, 4.0),
                                 "estimator.heart_rate_min_hz = " + number_text(k.heart_rate_min_hz));
  k.heart_rate_hz = s.number(st::estimator::heart_rate_hz, Range::closed(k.heart_rate_min_hz, k.heart_rate_max_hz),
                             "the tracker's range, estimator.heart_rate_min_hz .. heart_rate_max_hz");
  k.heart_rate_lock_s = s.number(st::estimator::heart_rate_lock_s);
  k.harmonics = s.integer(st::estimator::harmonics);
  k.flow_axis = s.integer(st::estimator::flow_axis, -1, c.axes - 1);
  const std::string model = s.choice(st::estimator::flow_model);
  k.flow_model = c.flow_knowledge == FlowKnowledge::kZero ? control::estimation::FlowModel::kZero
                 : model == "periodic"                   ? control::estimation::FlowModel::kPeriodic
                                                         : control::estimation::FlowModel::kRandomWalk;
  // Process noise of the filter (one-sided PSDs) and its gate, for benches whose plant departs from the model.
  k.accel_noise_psd = s.number(st::estimator::accel_noise_psd);
  k.flow_mean_noise_psd = s.number(st::estimator::flow_mean_noise_psd);
  k.flow_pulse_noise_psd = s.number(st::estimator::flow_pulse_noise_psd);
  k.gate_nis = s.number(st::estimator::gate_nis);
  read_health_limits(s, c);
  if (c.estimator == EstimatorKind::kKalman) {
    if (auto err = k.validate()) s.fail("kind", "= \"kalman\": " + err->message());
  }
  s.finish();
}

void read_reference(Section s, ControllerConfig& c) {
  const std::string mode = s.choice(st::reference::mode);
  c.reference_mode = mode == "joystick" ? ReferenceMode::kJoystick : ReferenceMode::kWaypoints;
  if (c.reference_mode == ReferenceMode::kWaypoints) {
    const auto rows = s.rows(st::reference::waypoints, 1, kMaxWaypoints);
    double last_t = -1.0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto& r = rows[i];
      if (r.size() != static_cast<std::size_t>(1 + c.axes))
        s.fail("waypoints", "[" + std::to_string(i) + "] has " + std::to_string(r.size()) + " entries; expected [t_s, " +
                                std::to_string(c.axes) + " positions in m]");
      if (r[0] <= last_t)
        s.fail("waypoints", "[" + std::to_string(i) + "] t_s = " + number_text(r[0]) + ": times must increase");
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
  auto values = std::make_shared<std::vector<SettingValue>>();
  Section root(root_table, path, values);
  ControllerConfig c;
  c.file = path;

  if (auto sc = root.optional_table("scenario")) {
    c.name = sc->text(st::scenario::name);
    c.description = sc->text(st::scenario::description);
    sc->finish();
  }
  {
    Section s = root.table("loop");
    c.rate_hz = s.number(st::loop::rate_hz);
    s.finish();
  }
  {
    Section s = root.table("axes");
    c.axes = s.integer(st::axes::count);
    s.finish();
  }
  read_plant(root.table("plant"), c);
  read_tuning(root.table("tuning"), c, overrides);
  read_coils(root.table("coils"), c);
  read_limits(root.table("limits"), c);  // after [coils]: the limits' ranges follow what the coils reach
  read_estimator(root.table("estimator"), c);
  read_reference(root.table("reference"), c);
  {
    Section s = root.table("hal");
    c.hal = s.choice(st::hal_section::kind) == "sim" ? HalKind::kSim : HalKind::kCan;
    s.finish();
  }
  if (c.estimator == EstimatorKind::kTruth && c.hal != HalKind::kSim)
    root.fail("estimator", "kind = \"truth\" exists only in simulation (hal.kind = \"sim\")");
  read_control_law(root.optional_table("control"), c);
  read_supervisor(root.optional_table("supervisor"), c);
  read_runtime(root.optional_table("runtime"), c);
  read_telemetry(root.optional_table("telemetry"), c);
  read_can(root.optional_table("can"), c);
  if (c.hal == HalKind::kCan && !c.can.present)
    root.fail("can", "missing: hal.kind = \"can\" needs a [can] section");
  read_igtl(root.optional_table("igtl"), c);
#ifndef EMA_HAVE_IGTL
  if (c.can.position_igtl)
    root.fail("can", "position_source = \"openigtlink\": this build has no OpenIGTLink (a cross build: Debian's "
                     "libopenigtlink-dev is built for the host architecture only)");
#endif
  if (c.can.position_igtl && !c.igtl.present)
    root.fail("igtl", "missing: [can] position_source = \"openigtlink\" needs an [igtl] section");
  if (c.igtl.present && !c.can.position_igtl)
    root.fail("igtl", "given, but [can] position_source is not \"openigtlink\": the section would do nothing");
  read_joystick(root.optional_table("joystick"), c);
  if (c.hal == HalKind::kCan && !c.joystick.present)
    root.fail("joystick", "missing: hal.kind = \"can\" needs a [joystick] section (source = \"evdev\" for the "
                          "operator's device, or \"scripted\" to play [sim.joystick] on a test bench)");
  for (const SectionReader& r : extra) r.read(root.optional_table(r.name), c);
  root.finish();
  c.values = *values;
  return c;
}

}  // namespace ema::firmware
