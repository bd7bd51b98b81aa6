// The board's settings table: every key of the controller's configuration, declared once with its kind,
// unit, allowed range, default and meaning (firmware/config/setting.hpp). The section readers read
// through these, --check-config prints what they read, and the README's key table is generated from
// kBoardSettings (ema-controller --settings-table); the simulation's and the emulated bench's sections
// have tables of their own (firmware/sim/sim_settings.hpp, bench/bench_settings.hpp).
#pragma once

#include "control/estimation/estimator_config.hpp"
#include "control/gradient_cap.hpp"
#include "control/types.hpp"
#include "firmware/config/setting.hpp"

#include <cstdint>
#include <limits>

namespace ema::firmware::settings {

inline constexpr int kEvdevKeyMax = 0x2ff;  ///< KEY_MAX of <linux/input.h> (checked where it is read)
inline constexpr int kEvdevAbsMax = 0x3f;   ///< ABS_MAX of <linux/input.h>

namespace scenario {
inline constexpr Setting name{.table = "scenario", .key = "name", .kind = SettingKind::kText,
    .default_note = "\"\"", .help = "a title for the scenario, printed at start"};
inline constexpr Setting description{.table = "scenario", .key = "description", .kind = SettingKind::kText,
    .default_note = "\"\"", .help = "what the scenario shows"};
}  // namespace scenario

namespace loop {
inline constexpr Setting rate_hz{.table = "loop", .key = "rate_hz", .kind = SettingKind::kNumber, .unit = "Hz",
    .range = Range::closed(10.0, 20000.0), .help = "rate of the control loop"};
}  // namespace loop

namespace axes {
inline constexpr Setting count{.table = "axes", .key = "count", .kind = SettingKind::kInteger,
    .range = Range::closed(1, control::kMaxAxes), .help = "axes controlled (1..3)"};
}  // namespace axes

namespace plant {
inline constexpr Setting radius_m{.table = "plant", .key = "radius_m", .kind = SettingKind::kNumber, .unit = "m",
    .range = Range::closed(1e-7, 1e-2), .help = "radius R of the robot, a magnetized sphere"};
inline constexpr Setting fluid_density_kg_m3{.table = "plant", .key = "fluid_density_kg_m3",
    .kind = SettingKind::kNumber, .unit = "kg/m^3", .range = Range::closed(100.0, 1e5),
    .help = "density of the blood"};
inline constexpr Setting viscosity_pa_s{.table = "plant", .key = "viscosity_pa_s", .kind = SettingKind::kNumber,
    .unit = "Pa s", .range = Range::closed(1e-5, 10.0), .help = "dynamic viscosity of the blood"};
inline constexpr Setting robot_density_kg_m3{.table = "plant", .key = "robot_density_kg_m3",
    .kind = SettingKind::kNumber, .unit = "kg/m^3", .range = Range::closed(100.0, 1e5),
    .help = "density of the robot"};
inline constexpr Setting magnetization_a_m{.table = "plant", .key = "magnetization_a_m",
    .kind = SettingKind::kNumber, .unit = "A/m", .range = Range::closed(1.0, 1e8),
    .help = "magnetization M of the robot"};
}  // namespace plant

namespace tuning {
inline constexpr Setting g1_s{.table = "tuning", .key = "g1_s", .kind = SettingKind::kNumber, .unit = "s",
    .range = Range::above(0.0, 10.0), .help = "first closed-loop time constant of the linearized plant"};
inline constexpr Setting g2_s{.table = "tuning", .key = "g2_s", .kind = SettingKind::kNumber, .unit = "s",
    .range = Range::above(0.0, 10.0), .help = "second closed-loop time constant"};
inline constexpr Setting tau_s{.table = "tuning", .key = "tau_s", .kind = SettingKind::kNumber, .unit = "s",
    .range = Range::above(0.0, 100.0), .help = "IMC filter time constant of the outer PI"};
inline constexpr Setting integral_rule{.table = "tuning", .key = "integral_rule", .kind = SettingKind::kChoice,
    .default_note = "\"imc\"", .choices = "imc|paper",
    .help = "Ki = 1/tau (imc, stable for every tuning) or the paper's literal Ki = 1/(g1 g2)"};
inline constexpr Setting anti_windup{.table = "tuning", .key = "anti_windup", .kind = SettingKind::kBoolean,
    .fallback = 1, .help = "the integrator refuses to grow in the direction a limit clipped"};
inline constexpr Setting allow_unstable{.table = "tuning", .key = "allow_unstable", .kind = SettingKind::kBoolean,
    .fallback = 0, .help = "run a tuning that fails the Routh-Hurwitz check (reproduction only)"};
}  // namespace tuning

namespace limits {
inline constexpr Setting gradient_cap_tpm{.table = "limits", .key = "gradient_cap_tpm",
    .kind = SettingKind::kNumber, .unit = "T/m", .range = Range::above(0.0, control::kGradientCapLimitTpm),
    .help = "magnitude cap of the gradient vector (hard limit 1e-2 T/m)"};
inline constexpr Setting max_speed_mps{.table = "limits", .key = "max_speed_mps", .kind = SettingKind::kNumber,
    .unit = "m/s", .range = Range::above(0.0, std::numeric_limits<double>::infinity()),
    .range_note = "(0, largest speed relative to the blood at the reachable gradient: gradient_cap_tpm, or less "
                  "where the coils' current limits bind first along an axis]",
    .help = "speed limit of the reference"};
inline constexpr Setting max_accel_mps2{.table = "limits", .key = "max_accel_mps2", .kind = SettingKind::kNumber,
    .unit = "m/s^2", .range = Range::above(0.0, std::numeric_limits<double>::infinity()),
    .range_note = "(0, a5 x reachable gradient]", .help = "acceleration limit of the reference"};
}  // namespace limits

namespace coils {
inline constexpr Setting actuation_tpm_per_a{.table = "coils", .key = "actuation_tpm_per_a",
    .kind = SettingKind::kMatrix, .unit = "T/m/A", .range_note = "axes rows of 1..16 coils",
    .help = "calibrated gradient per ampere of each coil"};
inline constexpr Setting current_limit_a{.table = "coils", .key = "current_limit_a",
    .kind = SettingKind::kNumberList, .unit = "A", .range = Range::above(0.0, 100.0),
    .range_note = "one per coil, each in (0, 100]", .help = "current limit of each coil"};
inline constexpr Setting max_condition{.table = "coils", .key = "max_condition", .kind = SettingKind::kNumber,
    .range = Range::closed(1.0, 1e6), .fallback = 1e3,
    .help = "largest condition number of the actuation matrix accepted"};
}  // namespace coils

namespace estimator {
inline constexpr Setting kind{.table = "estimator", .key = "kind", .kind = SettingKind::kChoice,
    .choices = "kalman|observer|truth",
    .help = "the latency-compensating EKF, a simple observer, or the simulation's truth"};
inline constexpr Setting flow{.table = "estimator", .key = "flow", .kind = SettingKind::kChoice,
    .default_note = "\"estimate\"", .choices = "estimate|zero|known",
    .help = "estimate the blood flow, assume none, or know it (truth only)"};
inline constexpr Setting starvation_s{.table = "estimator", .key = "starvation_s", .kind = SettingKind::kNumber,
    .unit = "s", .range = Range::above(0.0, 10.0), .default_note = "3 tracker periods + max_latency_s",
    .help = "no accepted measurement for this long: estimator fault"};
inline constexpr Setting position_gain{.table = "estimator", .key = "position_gain", .kind = SettingKind::kNumber,
    .range = Range::above(0.0, 1.0), .fallback = 0.5, .help = "observer: position correction per measurement"};
inline constexpr Setting velocity_gain{.table = "estimator", .key = "velocity_gain", .kind = SettingKind::kNumber,
    .range = Range::open(0.0, 2.0), .fallback = 0.1, .help = "observer: velocity correction per measurement"};
inline constexpr Setting measurement_rate_hz{.table = "estimator", .key = "measurement_rate_hz",
    .kind = SettingKind::kNumber, .unit = "Hz", .range = Range::closed(20.0, 200.0), .fallback = 100.0,
    .help = "EKF: the tracker's frame rate"};
inline constexpr Setting measurement_sigma_m{.table = "estimator", .key = "measurement_sigma_m",
    .kind = SettingKind::kNumber, .unit = "m", .range = Range::closed(1e-7, 1e-3), .fallback = 10e-6,
    .help = "EKF: the tracker's 1-sigma position noise"};
inline constexpr Setting max_latency_s{.table = "estimator", .key = "max_latency_s", .kind = SettingKind::kNumber,
    .unit = "s", .range = Range::closed(0.0, 0.1), .fallback = 0.030,
    .help = "EKF: the largest tracker latency compensated"};
inline constexpr Setting heart_rate_hz{.table = "estimator", .key = "heart_rate_hz", .kind = SettingKind::kNumber,
    .unit = "Hz", .range = Range::closed(0.3, 4.0), .range_note = "[heart_rate_min_hz, heart_rate_max_hz]",
    .fallback = 1.0, .help = "EKF: prior of the heart rate; the periodic flow model tracks the rate online from it"};
inline constexpr Setting heart_rate_min_hz{.table = "estimator", .key = "heart_rate_min_hz",
    .kind = SettingKind::kNumber, .unit = "Hz", .range = Range::closed(0.3, 4.0), .fallback = 0.8,
    .help = "EKF: lowest heart rate the tracker may reach"};
inline constexpr Setting heart_rate_max_hz{.table = "estimator", .key = "heart_rate_max_hz",
    .kind = SettingKind::kNumber, .unit = "Hz", .range = Range::closed(0.3, 4.0),
    .range_note = "[heart_rate_min_hz, 4]; = heart_rate_min_hz fixes the rate", .fallback = 2.0,
    .help = "EKF: highest heart rate the tracker may reach"};
inline constexpr Setting heart_rate_lock_s{.table = "estimator", .key = "heart_rate_lock_s",
    .kind = SettingKind::kNumber, .unit = "s", .range = Range::closed(0.2, 1e3), .fallback = 1.0,
    .help = "EKF: time constant of the heart-rate tracker's critically damped loop (docs/estimator.md)"};
inline constexpr Setting harmonics{.table = "estimator", .key = "harmonics", .kind = SettingKind::kInteger,
    .range = Range::closed(1, control::estimation::kMaxHarmonics), .fallback = 1,
    .help = "EKF: harmonics of the heart rate in the periodic flow model"};
inline constexpr Setting flow_axis{.table = "estimator", .key = "flow_axis", .kind = SettingKind::kInteger,
    .range = Range::closed(-1, control::kMaxAxes - 1),
    .range_note = "-1 (the vessel axis of [sim.flow]) .. axes - 1", .fallback = -1,
    .help = "EKF: the axis along the vessel"};
inline constexpr Setting flow_model{.table = "estimator", .key = "flow_model", .kind = SettingKind::kChoice,
    .default_note = "\"periodic\"", .choices = "periodic|random_walk",
    .help = "EKF: mean flow plus a cardiac harmonic, or a random walk"};
inline constexpr Setting accel_noise_psd{.table = "estimator", .key = "accel_noise_psd",
    .kind = SettingKind::kNumber, .unit = "m^2/s^3", .range = Range::closed(1e-14, 1.0),
    .fallback = control::estimation::kDefaultAccelNoisePsd,
    .help = "EKF: white acceleration noise (drag and gain model error)"};
inline constexpr Setting flow_mean_noise_psd{.table = "estimator", .key = "flow_mean_noise_psd",
    .kind = SettingKind::kNumber, .unit = "m^2/s^3", .range = Range::closed(1e-16, 1.0),
    .fallback = control::estimation::kDefaultFlowNoisePsd, .help = "EKF: random walk of the mean flow"};
inline constexpr Setting flow_pulse_noise_psd{.table = "estimator", .key = "flow_pulse_noise_psd",
    .kind = SettingKind::kNumber, .unit = "m^2/s^3", .range = Range::closed(1e-16, 1.0),
    .fallback = control::estimation::kDefaultFlowNoisePsd, .help = "EKF: random walk of each harmonic component"};
inline constexpr Setting gate_nis{.table = "estimator", .key = "gate_nis", .kind = SettingKind::kNumber,
    .range = Range::closed(0.0, 1e3), .fallback = 0.0,
    .help = "EKF: innovation gate on the NIS; 0 selects the 99.9 % chi-square point"};
inline constexpr Setting max_position_sigma_m{.table = "estimator", .key = "max_position_sigma_m",
    .kind = SettingKind::kNumber, .unit = "m", .range = Range::closed(1e-6, 1.0),
    .default_note = "max(1e-3, 2 x the prior's spread until the 2nd frame)",
    .help = "EKF: position 1-sigma beyond this is divergence"};
}  // namespace estimator

namespace reference {
inline constexpr Setting mode{.table = "reference", .key = "mode", .kind = SettingKind::kChoice,
    .choices = "joystick|waypoints", .help = "the operator's stick moves the reference, or scripted waypoints do"};
inline constexpr Setting waypoints{.table = "reference", .key = "waypoints", .kind = SettingKind::kMatrix,
    .unit = "s, m", .range_note = "[[t_s, x_m, ...], ...], 1..64 rows, times increasing",
    .default_note = "required when mode = \"waypoints\"",
    .help = "from t_s on, the reference moves to the position"};
}  // namespace reference

namespace hal_section {
inline constexpr Setting kind{.table = "hal", .key = "kind", .kind = SettingKind::kChoice, .choices = "sim|can",
    .help = "the simulated HAL (virtual time) or the board's CAN link"};
}  // namespace hal_section

namespace control_section {
inline constexpr Setting law{.table = "control", .key = "law", .kind = SettingKind::kChoice,
    .default_note = "\"glc\"", .choices = "glc|pid", .help = "the GLC, or the PID baseline of the comparison"};
}  // namespace control_section

namespace supervisor {
inline constexpr Setting position_timeout_s{.table = "supervisor", .key = "position_timeout_s",
    .kind = SettingKind::kNumber, .unit = "s", .range = Range::closed(0.001, 10.0),
    .default_note = "max(3 tracker periods, 0.05)", .help = "no new position for this long while driving: fault"};
inline constexpr Setting workspace_min_m{.table = "supervisor", .key = "workspace_min_m",
    .kind = SettingKind::kNumberList, .unit = "m", .range = Range::closed(-10.0, 10.0),
    .range_note = "one per axis, each below workspace_max_m", .fallback = -0.05,
    .help = "lower corner of the workspace box"};
inline constexpr Setting workspace_max_m{.table = "supervisor", .key = "workspace_max_m",
    .kind = SettingKind::kNumberList, .unit = "m", .range = Range::closed(-10.0, 10.0),
    .range_note = "one per axis", .fallback = 0.05, .help = "upper corner of the workspace box"};
inline constexpr Setting joystick_timeout_s{.table = "supervisor", .key = "joystick_timeout_s",
    .kind = SettingKind::kNumber, .unit = "s", .range = Range::closed(0.001, 10.0), .fallback = 0.1,
    .help = "a scripted or periodic joystick silent this long: hold"};
inline constexpr Setting e2e_fault_count{.table = "supervisor", .key = "e2e_fault_count",
    .kind = SettingKind::kInteger, .range = Range::closed(1, 100000), .fallback = 10,
    .help = "end-to-end rejections within e2e_window_s that make a fault"};
inline constexpr Setting e2e_window_s{.table = "supervisor", .key = "e2e_window_s", .kind = SettingKind::kNumber,
    .unit = "s", .range = Range::closed(0.001, 100.0), .fallback = 1.0,
    .help = "window of the end-to-end leaky bucket"};
inline constexpr Setting overrun_fault_count{.table = "supervisor", .key = "overrun_fault_count",
    .kind = SettingKind::kInteger, .range = Range::closed(1, 1000), .fallback = 3,
    .help = "consecutive loop overruns that make a fault"};
inline constexpr Setting position_frozen_frames{.table = "supervisor", .key = "position_frozen_frames",
    .kind = SettingKind::kInteger, .range = Range::closed(0, 100000), .range_note = "0 (never) .. 100000", .fallback = 10,
    .help = "tracker frames in a row repeating the one before exactly on every axis that make a fault while driving"};
}  // namespace supervisor

namespace runtime {
inline constexpr Setting priority{.table = "runtime", .key = "priority", .kind = SettingKind::kInteger,
    .range = Range::closed(0, 99), .fallback = 80,
    .help = "SCHED_FIFO priority of the loop thread; 0 keeps the default policy"};
inline constexpr Setting lock_memory{.table = "runtime", .key = "lock_memory", .kind = SettingKind::kBoolean,
    .fallback = 1, .help = "mlockall the process"};
inline constexpr Setting cpu{.table = "runtime", .key = "cpu", .kind = SettingKind::kInteger,
    .range = Range::closed(-1, 1023), .fallback = -1,
    .help = "CPU the loop thread is pinned to; -1 leaves the affinity alone"};
inline constexpr Setting hold_cpu_dma_latency{.table = "runtime", .key = "hold_cpu_dma_latency",
    .kind = SettingKind::kBoolean, .fallback = 1, .help = "hold /dev/cpu_dma_latency at 0 us while running"};
inline constexpr Setting require_clock_sync{.table = "runtime", .key = "require_clock_sync",
    .kind = SettingKind::kBoolean, .fallback = 0,
    .help = "the board's clock must be disciplined (NTP, PTP): --check-system fails while the kernel reports it "
            "unsynchronised"};
}  // namespace runtime

namespace telemetry {
inline constexpr Setting enabled{.table = "telemetry", .key = "enabled", .kind = SettingKind::kBoolean,
    .fallback = 1,
    .help = "publish the live telemetry stream (docs/telemetry.md) on the CAN HAL and in a paced simulation (--realtime)"};
inline constexpr Setting destination{.table = "telemetry", .key = "destination", .kind = SettingKind::kText,
    .default_note = "\"127.0.0.1\"", .help = "IPv4 address the telemetry datagrams are sent to (ema-monitor's host)"};
inline constexpr Setting port{.table = "telemetry", .key = "port", .kind = SettingKind::kInteger,
    .range = Range::closed(1, 65535), .fallback = 47100, .help = "UDP port of the telemetry datagrams"};
inline constexpr Setting rate_hz{.table = "telemetry", .key = "rate_hz", .kind = SettingKind::kNumber,
    .unit = "Hz", .range = Range::closed(1.0, 1000.0), .range_note = "[1, min(1000, loop.rate_hz)]", .fallback = 100.0,
    .help = "samples per second of the decimated stream; events are sent as they happen"};
}  // namespace telemetry

namespace can {
inline constexpr Setting interface{.table = "can", .key = "interface", .kind = SettingKind::kText,
    .range_note = "1..15 characters", .help = "the SocketCAN interface (can0, vcan0)"};
inline constexpr Setting fd{.table = "can", .key = "fd", .kind = SettingKind::kBoolean, .fallback = 0,
    .help = "CAN FD: one frame per cycle carries every setpoint"};
inline constexpr Setting bitrate_bps{.table = "can", .key = "bitrate_bps", .kind = SettingKind::kNumber,
    .unit = "bit/s", .range = Range::closed(1e4, 1e6), .fallback = 1e6,
    .help = "nominal bit rate (for the bus-load check)"};
inline constexpr Setting data_bitrate_bps{.table = "can", .key = "data_bitrate_bps", .kind = SettingKind::kNumber,
    .unit = "bit/s", .range = Range::closed(1e6, 8e6), .fallback = 5e6, .help = "CAN FD data-phase bit rate"};
inline constexpr Setting node_ids{.table = "can", .key = "node_ids", .kind = SettingKind::kNumberList,
    .range = Range::closed(1, 127), .range_note = "1..16 whole node IDs in 1..127",
    .help = "the coil driver nodes"};
inline constexpr Setting coil_nodes{.table = "can", .key = "coil_nodes", .kind = SettingKind::kNumberList,
    .range = Range::closed(1, 127), .range_note = "one node ID per coil", .help = "the node that drives each coil"};
inline constexpr Setting coil_channels{.table = "can", .key = "coil_channels", .kind = SettingKind::kNumberList,
    .range = Range::closed(0, 15), .range_note = "one per coil, whole, 0..15",
    .default_note = "0, 1, ... per node in order", .help = "the output of its node that drives each coil"};
inline constexpr Setting current_scale_a_per_count{.table = "can", .key = "current_scale_a_per_count",
    .kind = SettingKind::kNumber, .unit = "A", .range = Range::closed(1e-4, 1.0), .fallback = 0.01,
    .help = "current of one count of a setpoint"};
inline constexpr Setting controller_node_id{.table = "can", .key = "controller_node_id",
    .kind = SettingKind::kInteger, .range = Range::closed(1, 127), .fallback = 127,
    .help = "the controller's own node ID (its heartbeat)"};
inline constexpr Setting controller_heartbeat_period_s{.table = "can", .key = "controller_heartbeat_period_s",
    .kind = SettingKind::kNumber, .unit = "s", .range = Range::closed(0.01, 10.0), .fallback = 0.1,
    .help = "period of the controller's heartbeat"};
inline constexpr Setting heartbeat_period_s{.table = "can", .key = "heartbeat_period_s",
    .kind = SettingKind::kNumber, .unit = "s", .range = Range::closed(0.01, 10.0), .fallback = 0.1,
    .help = "period of the drivers' heartbeats"};
inline constexpr Setting heartbeat_timeout_factor{.table = "can", .key = "heartbeat_timeout_factor",
    .kind = SettingKind::kNumber, .range = Range::closed(1.5, 10.0), .fallback = 3.0,
    .help = "a driver's heartbeat missing this many periods: fault"};
inline constexpr Setting status_period_s{.table = "can", .key = "status_period_s", .kind = SettingKind::kNumber,
    .unit = "s", .range = Range::closed(1e-3, 10.0), .fallback = 0.02,
    .help = "period of the drivers' status frames"};
inline constexpr Setting watchdog_cycles{.table = "can", .key = "watchdog_cycles", .kind = SettingKind::kInteger,
    .range = Range::closed(1, 100), .fallback = 3,
    .help = "cycles without valid setpoints after which a driver de-energizes"};
inline constexpr Setting e2e_max_delta_counter{.table = "can", .key = "e2e_max_delta_counter",
    .kind = SettingKind::kInteger, .range = Range::closed(1, 14), .fallback = 2,
    .help = "largest alive-counter step accepted (frames lost in between)"};
inline constexpr Setting rx_buffer_bytes{.table = "can", .key = "rx_buffer_bytes", .kind = SettingKind::kInteger,
    .unit = "B", .range = Range::closed(4096, 1 << 26), .fallback = 1 << 20,
    .help = "receive buffer asked of the socket"};
inline constexpr Setting bus_load_limit{.table = "can", .key = "bus_load_limit", .kind = SettingKind::kNumber,
    .range = Range::closed(0.75, 1.0), .fallback = 0.9,
    .help = "measured bus load (every frame, 20 ms window) that is a flood: fault \"flood\""};
inline constexpr Setting position_bind{.table = "can", .key = "position_bind", .kind = SettingKind::kText,
    .default_note = "\"127.0.0.1\"", .help = "IPv4 address the position datagrams are received on"};
inline constexpr Setting position_port{.table = "can", .key = "position_port", .kind = SettingKind::kInteger,
    .range = Range::closed(1, 65535), .fallback = 47000, .help = "UDP port of the position datagrams"};
inline constexpr Setting position_source{.table = "can", .key = "position_source", .kind = SettingKind::kChoice,
    .default_note = "\"udp\"", .choices = "udp|openigtlink",
    .help = "where positions come from: the project's UDP datagram, or OpenIGTLink ([igtl])"};
inline constexpr Setting position_clock{.table = "can", .key = "position_clock", .kind = SettingKind::kChoice,
    .default_note = "\"same\"", .choices = "same|realtime|estimated",
    .help = "UDP datagram stamps: this host's CLOCK_MONOTONIC, its CLOCK_REALTIME, or another clock estimated online"};
inline constexpr Setting position_min_delay_s{.table = "can", .key = "position_min_delay_s",
    .kind = SettingKind::kNumber, .unit = "s", .range = Range::closed(0.0, 1.0), .fallback = 0.0,
    .help = "position_clock = \"estimated\": the known part of the smallest image-to-arrival delay (the tracker's "
            "processing time), which the estimate cannot tell from the clock offset; taken off every mapped stamp"};
inline constexpr Setting position_key_file{.table = "can", .key = "position_key_file", .kind = SettingKind::kText,
    .default_note = "\"\"",
    .help = "file of the 32-byte key that authenticates the datagrams (mode 0600 or 0400, relative to this file); "
            "\"\" = none: version 1, loopback only"};
inline constexpr Setting position_allow{.table = "can", .key = "position_allow", .kind = SettingKind::kText,
    .range_note = "up to 16 comma-separated IPv4 addresses", .default_note = "\"\"",
    .help = "senders whose datagrams are read, others counted and dropped; \"\" = any"};
inline constexpr Setting position_max_age_s{.table = "can", .key = "position_max_age_s",
    .kind = SettingKind::kNumber, .unit = "s", .range = Range::closed(0.001, 60.0), .fallback = 1.0,
    .help = "a datagram stamped more than this before the newest accepted one is too old (a replay)"};
inline constexpr Setting run_duration_s{.table = "can", .key = "run_duration_s", .kind = SettingKind::kNumber,
    .unit = "s", .range = Range::closed(0.0, 1e6), .fallback = 0.0,
    .help = "run time of the controller; 0 = until SIGINT/SIGTERM"};
inline constexpr Setting driver_wait_s{.table = "can", .key = "driver_wait_s", .kind = SettingKind::kNumber,
    .unit = "s", .range = Range::closed(0.01, 60.0), .fallback = 1.0,
    .help = "at start every driver's heartbeat must arrive within this"};
}  // namespace can

namespace igtl {
inline constexpr Setting role{.table = "igtl", .key = "role", .kind = SettingKind::kChoice, .default_note = "\"server\"",
    .choices = "server|client",
    .help = "server: the tracker connects here (3D Slicer style); client: connect to a tracking server (PlusServer)"};
inline constexpr Setting bind{.table = "igtl", .key = "bind", .kind = SettingKind::kText, .default_note = "\"127.0.0.1\"",
    .help = "server: IPv4 address listened on (one interface; OpenIGTLink has no authentication)"};
inline constexpr Setting port{.table = "igtl", .key = "port", .kind = SettingKind::kInteger,
    .range = Range::closed(1, 65535), .fallback = 18944, .help = "server: port listened on; client: the server's port"};
inline constexpr Setting host{.table = "igtl", .key = "host", .kind = SettingKind::kText, .default_note = "\"127.0.0.1\"",
    .help = "client: IPv4 address of the tracking server"};
inline constexpr Setting allowed_peers{.table = "igtl", .key = "allowed_peers", .kind = SettingKind::kText,
    .default_note = "\"127.0.0.1\"", .help = "server: comma-separated IPv4 addresses accepted; others are closed unread"};
inline constexpr Setting message{.table = "igtl", .key = "message", .kind = SettingKind::kChoice,
    .default_note = "\"transform\"", .choices = "transform|position|tdata",
    .help = "message type carrying the tool: TRANSFORM, POSITION or TDATA; others are rejected"};
inline constexpr Setting device{.table = "igtl", .key = "device", .kind = SettingKind::kText, .default_note = "\"\"",
    .help = "device name required in the header; empty accepts any"};
inline constexpr Setting element{.table = "igtl", .key = "element", .kind = SettingKind::kText, .default_note = "\"\"",
    .help = "tdata: the tool's element name; empty takes the first element"};
inline constexpr Setting units{.table = "igtl", .key = "units", .kind = SettingKind::kChoice, .default_note = "\"mm\"",
    .choices = "mm|m", .help = "unit of the tracker's positions (OpenIGTLink trackers stream millimetres)"};
inline constexpr Setting tracker_to_coil{.table = "igtl", .key = "tracker_to_coil", .kind = SettingKind::kMatrix,
    .unit = "m", .range_note = "4 rows of 4, rigid (rotation orthonormal within 1e-4, determinant +1), last row 0 0 0 1",
    .default_note = "identity", .help = "homogeneous transform from the tracker's frame to the coil frame, translation in m"};
inline constexpr Setting clock{.table = "igtl", .key = "clock", .kind = SettingKind::kChoice,
    .default_note = "\"estimated\"", .choices = "same|realtime|estimated",
    .help = "header timestamps: this host's CLOCK_MONOTONIC, its CLOCK_REALTIME, or another computer's clock estimated online"};
inline constexpr Setting reconnect_period_s{.table = "igtl", .key = "reconnect_period_s", .kind = SettingKind::kNumber,
    .unit = "s", .range = Range::closed(0.01, 60.0), .fallback = 0.5, .help = "client: wait between connection attempts"};
inline constexpr Setting stream_rate_hz{.table = "igtl", .key = "stream_rate_hz", .kind = SettingKind::kNumber,
    .unit = "Hz", .range = Range::closed(1.0, 1000.0), .default_note = "estimator.measurement_rate_hz",
    .help = "client: frame rate asked of the server with STT_TDATA or STT_TRANSFORM"};
inline constexpr Setting max_message_rate_hz{.table = "igtl", .key = "max_message_rate_hz", .kind = SettingKind::kNumber,
    .unit = "Hz", .range = Range::closed(1.0, 100000.0), .fallback = 500.0,
    .help = "messages beyond this rate (0.1 s burst) are a flood: counted and dropped unread"};
}  // namespace igtl

namespace joystick {
inline constexpr Setting source{.table = "joystick", .key = "source", .kind = SettingKind::kChoice,
    .default_note = "\"evdev\"", .choices = "evdev|scripted",
    .help = "the operator's evdev device, or [sim.joystick] plays the operator (bench tests)"};
inline constexpr Setting device{.table = "joystick", .key = "device", .kind = SettingKind::kText,
    .default_note = "\"/dev/input/event0\"", .help = "the evdev node; /dev/input/by-id/... survives re-plugging"};
inline constexpr Setting deadman_code{.table = "joystick", .key = "deadman_code", .kind = SettingKind::kInteger,
    .range = Range::closed(0, kEvdevKeyMax), .fallback = 0x120,
    .help = "EV_KEY code of the deadman (288, BTN_TRIGGER)"};
inline constexpr Setting reset_code{.table = "joystick", .key = "reset_code", .kind = SettingKind::kInteger,
    .range = Range::closed(-1, kEvdevKeyMax), .fallback = 0x121,
    .help = "EV_KEY code of the fault reset (289, BTN_THUMB); -1 none"};
inline constexpr Setting use_device_calibration{.table = "joystick", .key = "use_device_calibration",
    .kind = SettingKind::kBoolean, .fallback = 1, .help = "min and max from the device where it gives them"};
inline constexpr Setting silence_timeout_s{.table = "joystick", .key = "silence_timeout_s",
    .kind = SettingKind::kNumber, .unit = "s", .range = Range::closed(0.0, 10.0), .fallback = 0.0,
    .help = "no event for this long: joystick lost; 0 = off (evdev is silent while the stick is still)"};
inline constexpr Setting reopen_period_s{.table = "joystick", .key = "reopen_period_s",
    .kind = SettingKind::kNumber, .unit = "s", .range = Range::closed(0.0, 60.0), .range_note = "0, or 0.01 to 60",
    .fallback = 0.5, .help = "after a loss the device is opened again this often; 0 = the loss is latched"};
}  // namespace joystick

namespace joystick_axes {
inline constexpr Setting code{.table = "joystick.axes", .key = "code", .kind = SettingKind::kInteger,
    .range = Range::closed(0, kEvdevAbsMax), .default_note = "ABS_X, ABS_Y, ABS_Z",
    .help = "EV_ABS code of the axis, one [[joystick.axes]] per controlled axis"};
inline constexpr Setting min{.table = "joystick.axes", .key = "min", .kind = SettingKind::kInteger,
    .unit = "counts", .range = Range::closed(INT32_MIN, INT32_MAX), .default_note = "the device's calibration",
    .help = "raw value at full deflection one way (give min and max together)"};
inline constexpr Setting max{.table = "joystick.axes", .key = "max", .kind = SettingKind::kInteger,
    .unit = "counts", .range = Range::closed(INT32_MIN, INT32_MAX), .default_note = "the device's calibration",
    .help = "raw value at full deflection the other way"};
inline constexpr Setting center{.table = "joystick.axes", .key = "center", .kind = SettingKind::kInteger,
    .unit = "counts", .range = Range::closed(INT32_MIN, INT32_MAX), .default_note = "the middle of min..max",
    .help = "raw value at rest"};
inline constexpr Setting dead_zone{.table = "joystick.axes", .key = "dead_zone", .kind = SettingKind::kNumber,
    .range = Range::closed(0.0, 0.9), .fallback = 0.05,
    .help = "fraction of each half-range around the centre that reads as 0"};
inline constexpr Setting invert{.table = "joystick.axes", .key = "invert", .kind = SettingKind::kBoolean,
    .fallback = 0, .help = "negate the deflection"};
}  // namespace joystick_axes

/// Every board setting, in the order of the README's key table.
inline constexpr const Setting* kBoardSettings[] = {
    &scenario::name,
    &scenario::description,
    &loop::rate_hz,
    &axes::count,
    &plant::radius_m,
    &plant::fluid_density_kg_m3,
    &plant::viscosity_pa_s,
    &plant::robot_density_kg_m3,
    &plant::magnetization_a_m,
    &tuning::g1_s,
    &tuning::g2_s,
    &tuning::tau_s,
    &tuning::integral_rule,
    &tuning::anti_windup,
    &tuning::allow_unstable,
    &limits::gradient_cap_tpm,
    &limits::max_speed_mps,
    &limits::max_accel_mps2,
    &coils::actuation_tpm_per_a,
    &coils::current_limit_a,
    &coils::max_condition,
    &estimator::kind,
    &estimator::flow,
    &estimator::starvation_s,
    &estimator::position_gain,
    &estimator::velocity_gain,
    &estimator::measurement_rate_hz,
    &estimator::measurement_sigma_m,
    &estimator::max_latency_s,
    &estimator::heart_rate_hz,
    &estimator::heart_rate_min_hz,
    &estimator::heart_rate_max_hz,
    &estimator::heart_rate_lock_s,
    &estimator::harmonics,
    &estimator::flow_axis,
    &estimator::flow_model,
    &estimator::accel_noise_psd,
    &estimator::flow_mean_noise_psd,
    &estimator::flow_pulse_noise_psd,
    &estimator::gate_nis,
    &estimator::max_position_sigma_m,
    &reference::mode,
    &reference::waypoints,
    &hal_section::kind,
    &control_section::law,
    &supervisor::position_timeout_s,
    &supervisor::workspace_min_m,
    &supervisor::workspace_max_m,
    &supervisor::joystick_timeout_s,
    &supervisor::e2e_fault_count,
    &supervisor::e2e_window_s,
    &supervisor::overrun_fault_count,
    &supervisor::position_frozen_frames,
    &runtime::priority,
    &runtime::lock_memory,
    &runtime::cpu,
    &runtime::hold_cpu_dma_latency,
    &runtime::require_clock_sync,
    &telemetry::enabled,
    &telemetry::destination,
    &telemetry::port,
    &telemetry::rate_hz,
    &can::interface,
    &can::fd,
    &can::bitrate_bps,
    &can::data_bitrate_bps,
    &can::node_ids,
    &can::coil_nodes,
    &can::coil_channels,
    &can::current_scale_a_per_count,
    &can::controller_node_id,
    &can::controller_heartbeat_period_s,
    &can::heartbeat_period_s,
    &can::heartbeat_timeout_factor,
    &can::status_period_s,
    &can::watchdog_cycles,
    &can::e2e_max_delta_counter,
    &can::rx_buffer_bytes,
    &can::bus_load_limit,
    &can::position_bind,
    &can::position_port,
    &can::position_source,
    &can::position_clock,
    &can::position_min_delay_s,
    &can::position_key_file,
    &can::position_allow,
    &can::position_max_age_s,
    &can::run_duration_s,
    &can::driver_wait_s,
    &igtl::role,
    &igtl::bind,
    &igtl::port,
    &igtl::host,
    &igtl::allowed_peers,
    &igtl::message,
    &igtl::device,
    &igtl::element,
    &igtl::units,
    &igtl::tracker_to_coil,
    &igtl::clock,
    &igtl::reconnect_period_s,
    &igtl::stream_rate_hz,
    &igtl::max_message_rate_hz,
    &joystick::source,
    &joystick::device,
    &joystick::deadman_code,
    &joystick::reset_code,
    &joystick::use_device_calibration,
    &joystick::silence_timeout_s,
    &joystick::reopen_period_s,
    &joystick_axes::code,
    &joystick_axes::min,
    &joystick_axes::max,
    &joystick_axes::center,
    &joystick_axes::dead_zone,
    &joystick_axes::invert,
};

}  // namespace ema::firmware::settings
