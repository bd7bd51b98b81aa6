#include "firmware/config_reader.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <sstream>

namespace ema::firmware {
namespace {

/// Shortest text that reads back as the same double (0.05, not 0.050000000000000003).
std::string fmt(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string show(const toml::node& n) {
  std::ostringstream os;
  if (const auto* s = n.as_string()) {
    os << '"' << s->get() << '"';
  } else if (const auto* f = n.as_floating_point()) {
    os << fmt(f->get());
  } else if (n.is_table()) {
    os << "a table";
  } else if (n.is_array()) {
    os << "an array";
  } else {
    n.visit([&os](const auto& v) { os << v; });
  }
  return os.str();
}


void merge_into(toml::table& base, toml::table&& over) {
  for (auto&& [k, v] : over) {
    auto* existing = base.get(k);
    if (existing && existing->is_table() && v.is_table()) {
      merge_into(*existing->as_table(), std::move(*v.as_table()));
    } else {
      base.insert_or_assign(k, std::move(v));
    }
  }
}

toml::table load_one(const std::string& path, int depth) {
  if (depth > 8) throw ConfigError(path + ": include chain deeper than 8 files (an include loop?)");
  if (!std::filesystem::exists(path)) throw ConfigError(path + ": file not found");
  toml::table t;
  try {
    t = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << path << ":" << e.source().begin.line << ":" << e.source().begin.column << ": TOML syntax error: "
       << e.description();
    throw ConfigError(os.str());
  }
  if (auto* inc = t.get("include")) {
    const auto* name = inc->as_string();
    if (!name) throw ConfigError(path + ": include = " + show(*inc) + ": must be a file name string");
    const auto base_path =
        (std::filesystem::path(path).parent_path() / name->get()).lexically_normal().string();
    toml::table base = load_one(base_path, depth + 1);
    t.erase("include");
    merge_into(base, std::move(t));
    return base;
  }
  return t;
}

}  // namespace

bool Range::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string Range::text() const {
  std::string s = lo_open ? "(" : "[";
  s += std::isinf(lo) ? "-inf" : fmt(lo);
  s += ", ";
  s += std::isinf(hi) ? "inf" : fmt(hi);
  s += (hi_open || std::isinf(hi)) ? ")" : "]";
  return s;
}

toml::table load_toml_with_includes(const std::string& path) { return load_one(path, 0); }

Section::Section(const toml::table& table, std::string path, std::string file)
    : table_(&table), path_(std::move(path)), file_(std::move(file)) {}

std::string Section::file_of(const std::string& key) const {
  const toml::node* n = table_->get(key);
  const auto& src = n ? n->source() : table_->source();
  if (src.path && !src.path->empty()) {
    return *src.path + ":" + std::to_string(src.begin.line);
  }
  return file_;
}

void Section::fail(const std::string& key, const std::string& what) const {
  throw ConfigError(file_of(key) + ": " + key_path(key) + " " + what);
}

bool Section::has(const std::string& key) const { return table_->get(key) != nullptr; }

const toml::node* Section::get(const std::string& key) {
  used_.insert(key);
  return table_->get(key);
}

const toml::node& Section::require(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) {
    throw ConfigError(file_ + ": missing required key " + key_path(key));
  }
  return *n;
}

double Section::number(const std::string& key, const Range& r) {
  const toml::node& n = require(key);
  std::optional<double> v;
  if (const auto* f = n.as_floating_point()) v = f->get();
  if (const auto* i = n.as_integer()) v = static_cast<double>(i->get());
  if (!v) fail(key, "= " + show(n) + ": wrong type, expected a number in " + r.text());
  if (!r.contains(*v)) fail(key, "= " + show(n) + ": out of range, allowed " + r.text());
  return *v;
}

double Section::number_or(const std::string& key, double fallback, const Range& r) {
  return has(key) ? number(key, r) : (used_.insert(key), fallback);
}

int Section::integer(const std::string& key, int lo, int hi) {
  const toml::node& n = require(key);
  const auto* i = n.as_integer();
  const std::string allowed = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!i) fail(key, "= " + show(n) + ": wrong type, expected an integer in " + allowed);
  if (i->get() < lo || i->get() > hi) fail(key, "= " + show(n) + ": out of range, allowed " + allowed);
  return static_cast<int>(i->get());
}

int Section::integer_or(const std::string& key, int fallback, int lo, int hi) {
  return has(key) ? integer(key, lo, hi) : (used_.insert(key), fallback);
}

bool Section::boolean(const std::string& key) {
  const toml::node& n = require(key);
  const auto* b = n.as_boolean();
  if (!b) fail(key, "= " + show(n) + ": wrong type, expected true or false");
  return b->get();
}

bool Section::boolean_or(const std::string& key, bool fallback) {
  return has(key) ? boolean(key) : (used_.insert(key), fallback);
}

std::string Section::string(const std::string& key) {
  const toml::node& n = require(key);
  const auto* s = n.as_string();
  if (!s) fail(key, "= " + show(n) + ": wrong type, expected a string");
  return s->get();
}

std::string Section::string_or(const std::string& key, const std::string& fallback) {
  return has(key) ? string(key) : (used_.insert(key), fallback);
}

std::string Section::choice(const std::string& key, const std::vector<std::string>& allowed) {
  const std::string v = string(key);
  for (const auto& a : allowed)
    if (a == v) return v;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + ("\"" + a + "\"");
  fail(key, "= \"" + v + "\": not allowed, expected one of " + list);
}

std::string Section::choice_or(const std::string& key, const std::string& fallback,
                               const std::vector<std::string>& allowed) {
  return has(key) ? choice(key, allowed) : (used_.insert(key), fallback);
}

std::vector<double> Section::numbers(const std::string& key, const Range& r, std::size_t min_len,
                                     std::size_t max_len) {
  const toml::node& n = require(key);
  const auto* a = n.as_array();
  if (!a) fail(key, "= " + show(n) + ": wrong type, expected an array of numbers");
  if (a->size() < min_len || a->size() > max_len)
    fail(key, "has " + std::to_string(a->size()) + " entries, allowed " + std::to_string(min_len) + ".." +
                  std::to_string(max_len));
  std::vector<double> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& e = *a->get(i);
    std::optional<double> v;
    if (const auto* f = e.as_floating_point()) v = f->get();
    if (const auto* iv = e.as_integer()) v = static_cast<double>(iv->get());
    const std::string where = "[" + std::to_string(i) + "] = " + show(e);
    if (!v) fail(key, where + ": wrong type, expected a number");
    if (!r.contains(*v)) fail(key, where + ": out of range, allowed " + r.text());
    out.push_back(*v);
  }
  return out;
}

std::vector<std::vector<double>> Section::rows(const std::string& key, std::size_t min_rows,
                                               std::size_t max_rows) {
  const toml::node& n = require(key);
  const auto* a = n.as_array();
  if (!a) fail(key, "= " + show(n) + ": wrong type, expected an array of arrays of numbers");
  if (a->size() < min_rows || a->size() > max_rows)
    fail(key, "has " + std::to_string(a->size()) + " rows, allowed " + std::to_string(min_rows) + ".." +
                  std::to_string(max_rows));
  std::vector<std::vector<double>> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const auto* row = a->get(i)->as_array();
    if (!row) fail(key, "[" + std::to_string(i) + "] = " + show(*a->get(i)) + ": expected an array of numbers");
    std::vector<double> r;
    for (std::size_t j = 0; j < row->size(); ++j) {
      const toml::node& e = *row->get(j);
      std::optional<double> v;
      if (const auto* f = e.as_floating_point()) v = f->get();
      if (const auto* iv = e.as_integer()) v = static_cast<double>(iv->get());
      if (!v || !std::isfinite(*v))
        fail(key, "[" + std::to_string(i) + "][" + std::to_string(j) + "] = " + show(e) +
                      ": expected a finite number");
      r.push_back(*v);
    }
    out.push_back(std::move(r));
  }
  return out;
}

Section Section::table(const std::string& key) {
  const toml::node& n = require(key);
  const auto* t = n.as_table();
  if (!t) fail(key, "= " + show(n) + ": wrong type, expected a table [" + key_path(key) + "]");
  return Section(*t, key_path(key), file_);
}

std::optional<Section> Section::optional_table(const std::string& key) {
  if (!has(key)) {
    used_.insert(key);
    return std::nullopt;
  }
  return table(key);
}

std::vector<Section> Section::tables(const std::string& key, std::size_t min_len, std::size_t max_len) {
  const toml::node& n = require(key);
  const auto* a = n.as_array();
  if (!a || !a->is_array_of_tables())
    fail(key, "= " + show(n) + ": wrong type, expected an array of tables [[" + key_path(key) + "]]");
  if (a->size() < min_len || a->size() > max_len)
    fail(key, "has " + std::to_string(a->size()) + " entries, allowed " + std::to_string(min_len) + ".." +
                  std::to_string(max_len));
  std::vector<Section> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node* n_i = a->get(i);
    const toml::table* t = n_i ? n_i->as_table() : nullptr;
    if (!t) fail(key, "[" + std::to_string(i) + "]: expected a table");
    out.emplace_back(*t, key_path(key) + "[" + std::to_string(i) + "]", file_);
  }
  return out;
}

void Section::finish() const {
  for (auto&& [k, v] : *table_) {
    const std::string key(k.str());
    if (!used_.count(key)) fail(key, "= " + show(v) + ": unknown key (misspelt, or not valid in this section)");
  }
}

}  // namespace ema::firmware
