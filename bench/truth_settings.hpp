// The settings table of a bench truth file (ema-bench-sim --bench-truth FILE): how the emulated bench
// differs from the configuration it is commissioned against (bench/bench_truth.hpp).
#pragma once

#include "firmware/config/setting.hpp"

namespace ema::bench::settings {

namespace truth {
using firmware::Range;
using firmware::Setting;
using firmware::SettingKind;

inline constexpr Setting swapped_coils{.table = "truth", .key = "swapped_coils", .kind = SettingKind::kMatrix,
    .range_note = "pairs [a, b] of coil indices 0..coils-1", .default_note = "none",
    .help = "the channels configured for coils a and b follow each other's setpoint slot (crossed channel map)"};
inline constexpr Setting inverted_coils{.table = "truth", .key = "inverted_coils", .kind = SettingKind::kNumberList,
    .range = Range::closed(0, 15), .range_note = "coil indices 0..coils-1", .default_note = "none",
    .help = "channels that drive (and measure) the opposite of their setpoint"};
inline constexpr Setting dead_coils{.table = "truth", .key = "dead_coils", .kind = SettingKind::kNumberList,
    .range = Range::closed(0, 15), .range_note = "coil indices 0..coils-1", .default_note = "none",
    .help = "channels whose output stays at 0 A whatever the setpoint (open circuit)"};
inline constexpr Setting absent_nodes{.table = "truth", .key = "absent_nodes", .kind = SettingKind::kNumberList,
    .range = Range::closed(1, 127), .range_note = "configured node IDs", .default_note = "none",
    .help = "configured nodes that are not on the bus"};
inline constexpr Setting duplicate_nodes{.table = "truth", .key = "duplicate_nodes", .kind = SettingKind::kNumberList,
    .range = Range::closed(1, 127), .range_note = "configured node IDs", .default_note = "none",
    .help = "a second node answers with each of these IDs"};
inline constexpr Setting actuation_tpm_per_a{.table = "truth", .key = "actuation_tpm_per_a",
    .kind = SettingKind::kMatrix, .unit = "T/m/A", .range_note = "axes rows of coils entries",
    .default_note = "the configured [coils] matrix, perturbed by actuation_perturbation",
    .help = "the bench's true actuation matrix"};
inline constexpr Setting actuation_perturbation{.table = "truth", .key = "actuation_perturbation",
    .kind = SettingKind::kNumber, .range = Range::closed(0.0, 1.0), .fallback = 0.0,
    .help = "true matrix = configured x (1 + this x N(0, 1)) entry by entry, seeded by actuation_seed"};
inline constexpr Setting actuation_seed{.table = "truth", .key = "actuation_seed", .kind = SettingKind::kInteger,
    .range = Range::closed(0, 1e9), .fallback = 1, .help = "seed of the perturbation"};
inline constexpr Setting bandwidth_hz{.table = "truth", .key = "bandwidth_hz", .kind = SettingKind::kNumberList,
    .unit = "Hz", .range = Range::above(0.0, 1e5), .range_note = "one per coil, each in (0, 1e5]",
    .default_note = "[bench] coil_inductance_h and coil_resistance_ohm",
    .help = "each channel's current-loop bandwidth: first order, time constant 1 / (2 pi f)"};
inline constexpr Setting temperature_rise_c_per_a2{.table = "truth", .key = "temperature_rise_c_per_a2",
    .kind = SettingKind::kNumberList, .unit = "degC/A^2", .range = Range::closed(0.0, 100.0),
    .range_note = "one per coil, each in [0, 100]", .fallback = 0.0,
    .help = "steady temperature rise of each output stage per A^2 (I^2 R heating)"};
inline constexpr Setting thermal_time_constant_s{.table = "truth", .key = "thermal_time_constant_s",
    .kind = SettingKind::kNumber, .unit = "s", .range = Range::above(0.0, 1e4), .fallback = 2.0,
    .help = "first-order time constant of the output stages' temperature"};
inline constexpr Setting still_phantom{.table = "truth", .key = "still_phantom", .kind = SettingKind::kBoolean,
    .fallback = 0, .help = "no flow: the robot sits in a still phantom (calibration)"};
}  // namespace truth

/// Every setting of a bench truth file.
inline constexpr const firmware::Setting* kTruthSettings[] = {
    &truth::swapped_coils, &truth::inverted_coils, &truth::dead_coils, &truth::absent_nodes,
    &truth::duplicate_nodes, &truth::actuation_tpm_per_a, &truth::actuation_perturbation, &truth::actuation_seed,
    &truth::bandwidth_hz, &truth::temperature_rise_c_per_a2, &truth::thermal_time_constant_s,
    &truth::still_phantom,
};

}  // namespace ema::bench::settings
