// One setting of the configuration: its table, key, kind, unit, allowed range, default and meaning,
// declared once in a settings table (firmware/config/settings.hpp, and the tables of the simulation and
// the emulated bench). The section readers read through it, --check-config prints what was read with it,
// and the README's key table is generated from it (ema-controller --settings-table).
#pragma once

#include <cmath>
#include <limits>
#include <string>

namespace ema::firmware {

/// An interval of allowed values, open or closed at either end. Built only through the named
/// constructors, so every range in the tables reads the same way.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;

  static constexpr Range closed(double lo, double hi) { return {lo, hi, false, false}; }      ///< [lo, hi]
  static constexpr Range above(double lo, double hi) { return {lo, hi, true, false}; }       ///< (lo, hi]
  static constexpr Range open(double lo, double hi) { return {lo, hi, true, true}; }         ///< (lo, hi)
  static constexpr Range at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }
  static constexpr Range any() { return {}; }
  bool contains(double v) const;
  std::string text() const;
};

enum class SettingKind {
  kNumber,      ///< a finite number
  kInteger,     ///< a whole number
  kBoolean,     ///< true or false
  kText,        ///< a string
  kChoice,      ///< one of the words in Setting::choices
  kNumberList,  ///< an array of numbers, each in the range
  kMatrix,      ///< an array of arrays of numbers (a matrix or a script)
  kTable,       ///< a table of further settings
  kTables,      ///< an array of tables ([[key]])
};

inline constexpr double kRequired = std::numeric_limits<double>::quiet_NaN();  ///< Setting::fallback: no default

struct Setting {
  const char* table;                   ///< the TOML table that holds it ("plant", "sim.flow", "joystick.axes")
  const char* key;
  SettingKind kind;
  const char* unit = "";               ///< SI unit ("m", "s", "T/m"); "" for counts, flags, words and tables
  Range range = Range::any();          ///< allowed values (of each element of a list)
  const char* range_note = nullptr;    ///< the range in words where other settings bound it
  double fallback = kRequired;         ///< the default of a number, integer or boolean (1 = true)
  const char* default_note = nullptr;  ///< the default in words (a text's or choice's, or a derived one)
  const char* choices = nullptr;       ///< kChoice: the allowed words, separated by '|'
  const char* help = "";

  /// A value must be given: there is neither a default nor a derived one.
  bool required() const { return std::isnan(fallback) && default_note == nullptr; }
  /// "plant.radius_m"
  std::string path() const { return std::string(table) + "." + key; }
};

}  // namespace ema::firmware
