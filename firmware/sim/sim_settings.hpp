// The settings table of the simulation's [sim] section (firmware/config/setting.hpp): read by
// firmware/sim/scenario.cpp, printed by --check-config, and part of the README's key table.
#pragma once

#include "control/flow.hpp"
#include "control/types.hpp"
#include "firmware/config/setting.hpp"

#include <limits>
#include <numbers>

namespace ema::firmware::settings {

namespace sim {
inline constexpr Setting duration_s{.table = "sim", .key = "duration_s", .kind = SettingKind::kNumber, .unit = "s",
    .range = Range::above(0.0, 3600.0), .help = "virtual time the run lasts"};
inline constexpr Setting substep_s{.table = "sim", .key = "substep_s", .kind = SettingKind::kNumber, .unit = "s",
    .range = Range::closed(1e-7, std::numeric_limits<double>::infinity()), .range_note = "[1e-7, the loop period]",
    .default_note = "1e-3 or the loop period if shorter",
    .help = "integration step of the plant (RK4); with sim.coil_time_constant_s > 0 at most a tenth of it"};
inline constexpr Setting initial_position_m{.table = "sim", .key = "initial_position_m",
    .kind = SettingKind::kNumberList, .unit = "m", .range = Range::closed(-1.0, 1.0), .range_note = "one per axis",
    .help = "where the robot starts"};
inline constexpr Setting coil_time_constant_s{.table = "sim", .key = "coil_time_constant_s",
    .kind = SettingKind::kNumber, .unit = "s", .range = Range::closed(0.0, 1.0), .fallback = 0.0,
    .help = "first-order lag of the coil currents"};
inline constexpr Setting actuation_error{.table = "sim", .key = "actuation_error", .kind = SettingKind::kNumber,
    .range = Range::closed(-0.5, 0.5), .fallback = 0.0,
    .help = "relative error of the true actuation matrix against the calibrated one"};
}  // namespace sim

namespace sim_flow {
inline constexpr Setting profile{.table = "sim.flow", .key = "profile", .kind = SettingKind::kChoice,
    .choices = "constant|eq29|eq30",
    .help = "constant flow, the pulsatile eq. 29, or eq. 30 (halved from halve_after_s)"};
inline constexpr Setting mean_mps{.table = "sim.flow", .key = "mean_mps", .kind = SettingKind::kNumber,
    .unit = "m/s", .range = Range::closed(-1.0, 1.0), .help = "mean blood velocity v0"};
inline constexpr Setting pulse_amplitude{.table = "sim.flow", .key = "pulse_amplitude",
    .kind = SettingKind::kNumber, .range = Range::closed(0.0, 10.0), .fallback = 1.15,
    .help = "relative amplitude of the cardiac pulse"};
inline constexpr Setting pulse_frequency_hz{.table = "sim.flow", .key = "pulse_frequency_hz",
    .kind = SettingKind::kNumber, .unit = "Hz", .range = Range::closed(control::kMinHeartRateHz, control::kMaxHeartRateHz),
    .fallback = 1.0, .help = "heart rate of the flow at t = 0"};
inline constexpr Setting rate_drift_hz_per_s{.table = "sim.flow", .key = "rate_drift_hz_per_s",
    .kind = SettingKind::kNumber, .unit = "Hz/s", .range = Range::closed(-0.05, 0.05),
    .range_note = "[-0.05, 0.05], and the rate within [0.8, 2] Hz until duration_s", .fallback = 0.0,
    .help = "linear drift of the heart rate (the phase integrates the rate)"};
inline constexpr Setting beat_variability{.table = "sim.flow", .key = "beat_variability",
    .kind = SettingKind::kNumber, .unit = "beat", .range = Range::closed(0.0, control::kMaxBeatVariability),
    .range_note = "[0, 0.1], and every beat's rate within [0.8, 2] Hz", .fallback = 0.0,
    .help = "beat-to-beat variability: each beat starts up to this share of a beat off its nominal instant"};
inline constexpr Setting beat_seed{.table = "sim.flow", .key = "beat_seed", .kind = SettingKind::kInteger,
    .range = Range::closed(0, 1 << 30), .fallback = 1, .help = "seed of the beat-to-beat variability"};
inline constexpr Setting harmonics{.table = "sim.flow", .key = "harmonics", .kind = SettingKind::kNumberList,
    .range = Range::closed(0.0, 10.0), .range_note = "0..4 entries (harmonics 2..5), each in [0, 10]",
    .fallback = 0.0, .help = "relative amplitudes of the harmonics of the pulse, as pulse_amplitude is"};
inline constexpr Setting harmonic_phases_rad{.table = "sim.flow", .key = "harmonic_phases_rad",
    .kind = SettingKind::kNumberList, .unit = "rad", .range = Range::closed(-std::numbers::pi, std::numbers::pi),
    .range_note = "one per entry of harmonics, each in [-pi, pi]", .fallback = 0.0,
    .help = "phase of each harmonic against the fundamental's sine"};
inline constexpr Setting halve_after_s{.table = "sim.flow", .key = "halve_after_s", .kind = SettingKind::kNumber,
    .unit = "s", .range = Range::closed(0.0, 3600.0), .fallback = 12.0,
    .help = "eq. 30: the flow halves from then on"};
inline constexpr Setting axis{.table = "sim.flow", .key = "axis", .kind = SettingKind::kInteger,
    .range = Range::closed(0, control::kMaxAxes - 1), .range_note = "0..axes - 1", .fallback = 0,
    .help = "the axis along the vessel"};
}  // namespace sim_flow

namespace sim_sensor {
inline constexpr Setting rate_hz{.table = "sim.sensor", .key = "rate_hz", .kind = SettingKind::kNumber,
    .unit = "Hz", .range = Range::closed(1.0, 10000.0), .help = "frame rate of the tracker"};
inline constexpr Setting latency_s{.table = "sim.sensor", .key = "latency_s", .kind = SettingKind::kNumber,
    .unit = "s", .range = Range::closed(0.0, 1.0), .help = "age of a frame when it reaches the controller"};
inline constexpr Setting noise_sigma_m{.table = "sim.sensor", .key = "noise_sigma_m", .kind = SettingKind::kNumber,
    .unit = "m", .range = Range::closed(0.0, 1e-2), .help = "1-sigma position noise of the tracker"};
inline constexpr Setting seed{.table = "sim.sensor", .key = "seed", .kind = SettingKind::kInteger,
    .range = Range::closed(0, 1 << 30), .fallback = 1, .help = "seed of the noise"};
inline constexpr Setting stop_after_s{.table = "sim.sensor", .key = "stop_after_s", .kind = SettingKind::kNumber,
    .unit = "s", .range = Range::at_least(0.0), .fallback = std::numeric_limits<double>::infinity(),
    .help = "fault injection: the tracker stops sending"};
inline constexpr Setting freeze_after_s{.table = "sim.sensor", .key = "freeze_after_s",
    .kind = SettingKind::kNumber, .unit = "s", .range = Range::at_least(0.0),
    .fallback = std::numeric_limits<double>::infinity(),
    .help = "fault injection: the tracker repeats its last position"};
}  // namespace sim_sensor

namespace sim_joystick {
inline constexpr Setting script{.table = "sim.joystick", .key = "script", .kind = SettingKind::kMatrix,
    .unit = "s, 1",
    .range_note = "[[t_s, deadman 0|1, deflection in [-1, 1] per axis], ...], 1..256 rows, times increasing",
    .help = "the simulated operator"};
}  // namespace sim_joystick

namespace sim_faults {
inline constexpr Setting heartbeat_stop_after_s{.table = "sim.faults", .key = "heartbeat_stop_after_s",
    .kind = SettingKind::kNumber, .unit = "s", .range = Range::at_least(0.0),
    .fallback = std::numeric_limits<double>::infinity(), .help = "a driver's heartbeat stops"};
inline constexpr Setting emergency_after_s{.table = "sim.faults", .key = "emergency_after_s",
    .kind = SettingKind::kNumber, .unit = "s", .range = Range::at_least(0.0),
    .fallback = std::numeric_limits<double>::infinity(), .help = "a driver sends an emergency"};
inline constexpr Setting driver_not_operational_after_s{.table = "sim.faults",
    .key = "driver_not_operational_after_s", .kind = SettingKind::kNumber, .unit = "s",
    .range = Range::at_least(0.0), .fallback = std::numeric_limits<double>::infinity(),
    .help = "a driver leaves operational without an emergency"};
inline constexpr Setting bus_off_after_s{.table = "sim.faults", .key = "bus_off_after_s",
    .kind = SettingKind::kNumber, .unit = "s", .range = Range::at_least(0.0),
    .fallback = std::numeric_limits<double>::infinity(), .help = "the bus goes off"};
inline constexpr Setting joystick_disconnect_after_s{.table = "sim.faults", .key = "joystick_disconnect_after_s",
    .kind = SettingKind::kNumber, .unit = "s", .range = Range::at_least(0.0),
    .fallback = std::numeric_limits<double>::infinity(), .help = "the joystick goes silent"};
inline constexpr Setting estimate_non_finite_after_s{.table = "sim.faults", .key = "estimate_non_finite_after_s",
    .kind = SettingKind::kNumber, .unit = "s", .range = Range::at_least(0.0),
    .fallback = std::numeric_limits<double>::infinity(),
    .help = "the estimator's velocity becomes NaN while it reports itself healthy"};
inline constexpr Setting position_non_finite_after_s{.table = "sim.faults", .key = "position_non_finite_after_s",
    .kind = SettingKind::kNumber, .unit = "s", .range = Range::at_least(0.0),
    .fallback = std::numeric_limits<double>::infinity(), .help = "the tracker sends NaN positions"};
inline constexpr Setting e2e_rejections_per_s{.table = "sim.faults", .key = "e2e_rejections_per_s",
    .kind = SettingKind::kNumber, .unit = "1/s", .range = Range::closed(0.0, 1e5), .fallback = 0.0,
    .help = "end-to-end rejections the drivers' link reports; 0 = none"};
inline constexpr Setting e2e_rejections_after_s{.table = "sim.faults", .key = "e2e_rejections_after_s",
    .kind = SettingKind::kNumber, .unit = "s", .range = Range::at_least(0.0), .fallback = 0.0,
    .help = "the rejections start then"};
}  // namespace sim_faults

/// Every setting of [sim], in the order of the README's key table.
inline constexpr const Setting* kSimSettings[] = {
    &sim::duration_s,
    &sim::substep_s,
    &sim::initial_position_m,
    &sim::coil_time_constant_s,
    &sim::actuation_error,
    &sim_flow::profile,
    &sim_flow::mean_mps,
    &sim_flow::pulse_amplitude,
    &sim_flow::pulse_frequency_hz,
    &sim_flow::rate_drift_hz_per_s,
    &sim_flow::beat_variability,
    &sim_flow::beat_seed,
    &sim_flow::harmonics,
    &sim_flow::harmonic_phases_rad,
    &sim_flow::halve_after_s,
    &sim_flow::axis,
    &sim_sensor::rate_hz,
    &sim_sensor::latency_s,
    &sim_sensor::noise_sigma_m,
    &sim_sensor::seed,
    &sim_sensor::stop_after_s,
    &sim_sensor::freeze_after_s,
    &sim_joystick::script,
    &sim_faults::heartbeat_stop_after_s,
    &sim_faults::emergency_after_s,
    &sim_faults::driver_not_operational_after_s,
    &sim_faults::bus_off_after_s,
    &sim_faults::joystick_disconnect_after_s,
    &sim_faults::estimate_non_finite_after_s,
    &sim_faults::position_non_finite_after_s,
    &sim_faults::e2e_rejections_per_s,
    &sim_faults::e2e_rejections_after_s,
};

}  // namespace ema::firmware::settings
