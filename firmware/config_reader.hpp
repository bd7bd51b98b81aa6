// Strict reading of TOML configuration: every key is typed, range-checked and accounted for.
//
// Errors name the file, the key, the value and what is allowed. Unknown keys are errors, so a misspelt
// key cannot silently fall back to a default. Start-up only: allocates freely.
#pragma once

#include <toml++/toml.h>

#include <limits>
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

/// An interval of allowed values; open or closed at either end.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;

  static Range positive(double hi = std::numeric_limits<double>::infinity()) { return {0.0, hi, true, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }
  bool contains(double v) const;
  std::string text() const;
};

/// Loads a TOML file. A top-level key `include = "other.toml"` (relative to the file) names a base file
/// whose tables the including file overrides key by key.
toml::table load_toml_with_includes(const std::string& path);

/// One table of the configuration, with its dotted path.
class Section {
 public:
  Section(const toml::table& table, std::string path, std::string file);

  bool has(const std::string& key) const;
  double number(const std::string& key, const Range& r);
  double number_or(const std::string& key, double fallback, const Range& r);
  int integer(const std::string& key, int lo, int hi);
  int integer_or(const std::string& key, int fallback, int lo, int hi);
  bool boolean(const std::string& key);
  bool boolean_or(const std::string& key, bool fallback);
  std::string string(const std::string& key);
  std::string string_or(const std::string& key, const std::string& fallback);
  /// One of the allowed words.
  std::string choice(const std::string& key, const std::vector<std::string>& allowed);
  std::string choice_or(const std::string& key, const std::string& fallback,
                        const std::vector<std::string>& allowed);
  /// An array of numbers, each in r, with a length in [min_len, max_len].
  std::vector<double> numbers(const std::string& key, const Range& r, std::size_t min_len, std::size_t max_len);
  /// An array of arrays of numbers (a matrix or a script).
  std::vector<std::vector<double>> rows(const std::string& key, std::size_t min_rows, std::size_t max_rows);
  Section table(const std::string& key);
  std::optional<Section> optional_table(const std::string& key);
  /// An array of tables ([[key]] in TOML) of min_len..max_len entries; entry i is named key[i].
  std::vector<Section> tables(const std::string& key, std::size_t min_len, std::size_t max_len);

  /// Fails on any key of this table that was not read. Call once the section is fully read.
  void finish() const;

  std::string key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  std::string file_of(const std::string& key) const;
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;

 private:
  const toml::node* get(const std::string& key);
  const toml::node& require(const std::string& key);

  const toml::table* table_;
  std::string path_;
  std::string file_;
  std::set<std::string> used_;
};

}  // namespace ema::firmware
