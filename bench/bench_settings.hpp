// The settings table of the emulated bench's [bench] section (firmware/config/setting.hpp): read by
// bench/bench_config.cpp and part of the README's key table (ema-bench-sim --settings-table).
#pragma once

#include "firmware/config/setting.hpp"

namespace ema::bench::settings {

using firmware::Range;
using firmware::Setting;
using firmware::SettingKind;

namespace bench {
inline constexpr Setting coil_inductance_h{.table = "bench", .key = "coil_inductance_h",
    .kind = SettingKind::kNumberList, .unit = "H", .range = Range::above(0.0, 10.0),
    .range_note = "one per coil, each in (0, 10]", .fallback = 1e-3, .help = "inductance L of each emulated coil"};
inline constexpr Setting coil_resistance_ohm{.table = "bench", .key = "coil_resistance_ohm",
    .kind = SettingKind::kNumberList, .unit = "ohm", .range = Range::above(0.0, 1e3),
    .range_note = "one per coil, each in (0, 1000]", .fallback = 1.0,
    .help = "resistance R of each coil; L/R is its current loop's time constant"};
inline constexpr Setting temperature_c{.table = "bench", .key = "temperature_c", .kind = SettingKind::kNumber,
    .unit = "degC", .range = Range::closed(-40.0, 120.0), .fallback = 35.0,
    .help = "output stage temperature the nodes report"};
inline constexpr Setting supply_v{.table = "bench", .key = "supply_v", .kind = SettingKind::kNumber, .unit = "V",
    .range = Range::closed(0.0, 63.75), .fallback = 48.0, .help = "supply voltage the nodes report"};
}  // namespace bench

/// Every setting of [bench].
inline constexpr const Setting* kBenchSettings[] = {
    &bench::coil_inductance_h,
    &bench::coil_resistance_ohm,
    &bench::temperature_c,
    &bench::supply_v,
};

}  // namespace ema::bench::settings
