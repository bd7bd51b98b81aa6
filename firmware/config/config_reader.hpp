// Strict reading of TOML configuration: every key is typed, range-checked and accounted for.
//
// Errors name the file, the key, the value and what is allowed. Unknown keys are errors, so a misspelt
// key cannot silently fall back to a default. Every value is read through its Setting (its kind, range and
// default come from the settings table) and recorded, so --check-config can print what was read.
// Start-up only: allocates freely.
#pragma once

#include "firmware/config/setting.hpp"

#include <toml++/toml.h>

#include <cstddef>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace ema::firmware {

/// A configuration problem; what() names file, key, value and the allowed range.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One value as it was read: given in the file, or the default.
struct SettingValue {
  const Setting* setting = nullptr;
  std::string path;   ///< dotted, with the table's index for [[tables]]: "joystick.axes[0].code"
  std::string value;  ///< as TOML would write it
  bool defaulted = false;
};

/// Largest configuration file read, per file (an include is a file of its own): 1 MiB, a thousand times
/// the largest shipped one. A larger file is refused from its size before any of it is read.
inline constexpr std::size_t kConfigFileMaxBytes = std::size_t{1} << 20;

/// Loads a TOML file. A top-level key `include = "other.toml"` (relative to the file) names a base file
/// whose tables the including file overrides key by key.
///
/// Only regular files are read: a directory, FIFO, device or socket is refused from stat() before it is
/// opened (a FIFO is never opened, so a pipe without a writer cannot block start-up), and so is a file
/// larger than kConfigFileMaxBytes. A file that cannot be opened or read is refused with the system's
/// reason. Every such error names the file, and for an included file also the including file and the line
/// of its include.
toml::table load_toml_with_includes(const std::string& path);

/// One table of the configuration, with its dotted path.
class Section {
 public:
  /// The root of a file; what is read from it and from its sub-tables is recorded into values.
  Section(const toml::table& table, std::string file, std::shared_ptr<std::vector<SettingValue>> values);

  bool has(const Setting& s) const { return has(s.key); }
  bool has(const std::string& key) const;

  /// A number in the table's range; the table's default when absent (ConfigError when it is required).
  double number(const Setting& s) { return number(s, s.range); }
  /// A number in r: the table's range narrowed by other settings (the setting's range_note says how).
  double number(const Setting& s, const Range& r);
  /// As number(s, r), where bound_by says what narrowed r: an out-of-range error ends with ": bound_by".
  double number(const Setting& s, const Range& r, const std::string& bound_by);
  /// A number whose default derives from other settings (the setting's default_note says how).
  double number_or(const Setting& s, double fallback);
  /// A whole number in the table's range (or in [lo, hi] where other settings bound it).
  int integer(const Setting& s) { return integer(s, static_cast<int>(s.range.lo), static_cast<int>(s.range.hi)); }
  int integer(const Setting& s, int lo, int hi);
  int integer_or(const Setting& s, int fallback);
  bool boolean(const Setting& s);
  /// A string; a default given as a quoted word in default_note when absent.
  std::string text(const Setting& s);
  /// One of the words of s.choices.
  std::string choice(const Setting& s);
  /// An array of min_len..max_len numbers, each in the table's range; absent, max_len copies of the
  /// table's default where it has one.
  std::vector<double> numbers(const Setting& s, std::size_t min_len, std::size_t max_len);
  /// An array of min_rows..max_rows arrays of finite numbers (a matrix or a script).
  std::vector<std::vector<double>> rows(const Setting& s, std::size_t min_rows, std::size_t max_rows);

  Section table(const std::string& key);
  std::optional<Section> optional_table(const std::string& key);
  /// An array of tables ([[key]] in TOML) of min_len..max_len entries; entry i is named key[i].
  std::vector<Section> tables(const std::string& key, std::size_t min_len, std::size_t max_len);

  /// Fails on any key of this table that was not read. Call once the section is fully read.
  void finish() const;

  std::string key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  std::string file_of(const std::string& key) const;
  /// The path of the file that gives key (an included file's for a key it gives), without the line.
  std::string source_path(const std::string& key) const;
  /// "file: path.key", where a message about key starts.
  std::string where(const std::string& key) const { return file_of(key) + ": " + key_path(key); }
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  [[noreturn]] void fail(const Setting& s, const std::string& what) const { fail(s.key, what); }

 private:
  Section(const toml::table& table, std::string path, std::string file,
          std::shared_ptr<std::vector<SettingValue>> values);
  const toml::node* get(const std::string& key);
  const toml::node& require(const Setting& s);
  /// Absent and not required: records the default and returns true.
  bool defaulted(const Setting& s, const std::string& value_text);
  void record(const Setting& s, const std::string& value_text, bool is_default);

  const toml::table* table_;
  std::string path_;
  std::string file_;
  std::set<std::string> used_;
  std::shared_ptr<std::vector<SettingValue>> values_;
};

/// Shortest text that reads back as the same double (0.05, not 0.050000000000000003).
std::string number_text(double v);

}  // namespace ema::firmware
