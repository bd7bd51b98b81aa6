#include "firmware/config/config_reader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <sstream>

namespace ema::firmware {
namespace {

std::string fmt(double v) { return number_text(v); }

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

/// What kind of file st describes, when it is not a regular file ("a directory", "a FIFO (named pipe)").
std::string not_regular(const struct stat& st) {
  if (S_ISDIR(st.st_mode)) return "a directory";
  if (S_ISFIFO(st.st_mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(st.st_mode)) return "a character device";
  if (S_ISBLK(st.st_mode)) return "a block device";
  if (S_ISSOCK(st.st_mode)) return "a socket";
  return "not a regular file";
}

std::string size_refusal(std::uintmax_t bytes, bool at_least) {
  return std::string(at_least ? "is more than " : "is ") + std::to_string(bytes) + " bytes, larger than the " +
         std::to_string(kConfigFileMaxBytes) + "-byte (1 MiB) limit on a configuration file";
}

/// Closes a descriptor on every way out.
struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

/// The text of the file at path, or why it cannot be a configuration file ("is a directory", "cannot be
/// opened: Permission denied"). The kind and the size are checked with stat() before the file is opened,
/// so a FIFO is never opened (it could block) and an oversized file is refused without reading it; the
/// open is non-blocking and the descriptor is checked again, in case the path changed in between.
std::string read_config_file(const std::string& path, std::string& why) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    const int err = errno;
    struct stat link {};
    if (err == ENOENT && ::lstat(path.c_str(), &link) == 0 && S_ISLNK(link.st_mode)) {
      std::error_code ec;
      const auto target = std::filesystem::read_symlink(path, ec);
      why = "file not found (a symbolic link to \"" + (ec ? std::string("?") : target.string()) +
            "\", which does not exist)";
    } else if (err == ENOENT) {
      why = "file not found";
    } else {
      why = std::string("cannot be looked up: ") + std::strerror(err);
    }
    return {};
  }
  if (!S_ISREG(st.st_mode)) {
    why = "is " + not_regular(st) + ", not a configuration file (only regular files are read)";
    return {};
  }
  if (static_cast<std::uintmax_t>(st.st_size) > kConfigFileMaxBytes) {
    why = size_refusal(static_cast<std::uintmax_t>(st.st_size), false);
    return {};
  }
  const Fd f{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC)};
  if (f.fd < 0) {
    why = std::string("cannot be opened: ") + std::strerror(errno);
    return {};
  }
  if (::fstat(f.fd, &st) != 0) {
    why = std::string("cannot be read: ") + std::strerror(errno);
    return {};
  }
  if (!S_ISREG(st.st_mode)) {  // replaced between stat() and open()
    why = "is " + not_regular(st) + ", not a configuration file (only regular files are read)";
    return {};
  }
  std::string text;
  char buf[16384];
  for (;;) {
    const ssize_t n = ::read(f.fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      why = std::string("cannot be read: ") + std::strerror(errno);
      return {};
    }
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    if (text.size() > kConfigFileMaxBytes) {  // grew since stat(), or a file whose size stat() does not tell
      why = size_refusal(kConfigFileMaxBytes, true);
      return {};
    }
  }
  return text;
}

/// site: "" for the file named on the command line; for an included file, the include that named it
/// ("scenario.toml:1: include = \"base.toml\": "), which every error of the file itself starts with.
toml::table load_one(const std::string& path, int depth, const std::string& site) {
  if (depth > 8) throw ConfigError(site + path + ": include chain deeper than 8 files (an include loop?)");
  std::string why;
  const std::string text = read_config_file(path, why);
  if (!why.empty()) throw ConfigError(site + path + ": " + why);
  toml::table t;
  try {
    t = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << path << ":" << e.source().begin.line << ":" << e.source().begin.column << ": TOML syntax error: "
       << e.description();
    throw ConfigError(os.str());
  }
  if (auto* inc = t.get("include")) {
    const std::string here = path + ":" + std::to_string(inc->source().begin.line) + ": include = " + show(*inc);
    const auto* name = inc->as_string();
    if (!name) throw ConfigError(here + ": wrong type, expected a file name string (relative to this file)");
    const auto base_path =
        (std::filesystem::path(path).parent_path() / name->get()).lexically_normal().string();
    toml::table base = load_one(base_path, depth + 1, here + ": ");
    t.erase("include");
    merge_into(base, std::move(t));
    return base;
  }
  return t;
}

std::string list_text(const std::vector<double>& v) {
  std::string t = "[";
  for (std::size_t i = 0; i < v.size(); ++i) t += (i ? ", " : "") + fmt(v[i]);
  return t + "]";
}

std::string quoted(const std::string& v) { return "\"" + v + "\""; }

/// The word of a default_note written as a quoted word ("\"imc\"" -> imc); empty when it is not one.
std::optional<std::string> quoted_default(const Setting& s) {
  if (!s.default_note) return std::nullopt;
  const std::string d = s.default_note;
  if (d.size() < 2 || d.front() != '"' || d.back() != '"') return std::nullopt;
  return d.substr(1, d.size() - 2);
}

std::vector<std::string> words(const char* choices) {
  std::vector<std::string> out;
  std::string w;
  for (const char* c = choices; c && *c; ++c) {
    if (*c == '|') {
      out.push_back(w);
      w.clear();
    } else {
      w += *c;
    }
  }
  out.push_back(w);
  return out;
}

std::optional<double> as_number(const toml::node& n) {
  if (const auto* f = n.as_floating_point()) return f->get();
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  return std::nullopt;
}

}  // namespace

std::string number_text(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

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

toml::table load_toml_with_includes(const std::string& path) { return load_one(path, 0, ""); }

Section::Section(const toml::table& table, std::string file, std::shared_ptr<std::vector<SettingValue>> values)
    : Section(table, "", std::move(file), std::move(values)) {}

Section::Section(const toml::table& table, std::string path, std::string file,
                 std::shared_ptr<std::vector<SettingValue>> values)
    : table_(&table), path_(std::move(path)), file_(std::move(file)), values_(std::move(values)) {}

std::string Section::file_of(const std::string& key) const {
  const toml::node* n = table_->get(key);
  const auto& src = n ? n->source() : table_->source();
  if (src.path && !src.path->empty()) {
    return *src.path + ":" + std::to_string(src.begin.line);
  }
  return file_;
}

std::string Section::source_path(const std::string& key) const {
  const toml::node* n = table_->get(key);
  const auto& src = n ? n->source() : table_->source();
  return src.path && !src.path->empty() ? *src.path : file_;
}

void Section::fail(const std::string& key, const std::string& what) const {
  throw ConfigError(file_of(key) + ": " + key_path(key) + " " + what);
}

bool Section::has(const std::string& key) const { return table_->get(key) != nullptr; }

const toml::node* Section::get(const std::string& key) {
  used_.insert(key);
  return table_->get(key);
}

const toml::node& Section::require(const Setting& s) {
  const toml::node* n = get(s.key);
  if (!n) throw ConfigError(file_ + ": missing required key " + key_path(s.key));
  return *n;
}

void Section::record(const Setting& s, const std::string& value_text, bool is_default) {
  if (values_) values_->push_back({&s, key_path(s.key), value_text, is_default});
}

bool Section::defaulted(const Setting& s, const std::string& value_text) {
  if (has(s.key) || s.required()) return false;
  used_.insert(s.key);
  record(s, value_text, true);
  return true;
}

double Section::number(const Setting& s, const Range& r) { return number(s, r, ""); }

double Section::number(const Setting& s, const Range& r, const std::string& bound_by) {
  if (defaulted(s, fmt(s.fallback))) return s.fallback;
  const toml::node& n = require(s);
  const std::optional<double> v = as_number(n);
  if (!v) fail(s, "= " + show(n) + ": wrong type, expected a number in " + r.text());
  if (!r.contains(*v))
    fail(s, "= " + show(n) + ": out of range, allowed " + r.text() + (bound_by.empty() ? "" : ": " + bound_by));
  record(s, fmt(*v), false);
  return *v;
}

double Section::number_or(const Setting& s, double fallback) {
  if (!has(s.key)) {
    used_.insert(s.key);
    record(s, fmt(fallback), true);
    return fallback;
  }
  return number(s);
}

int Section::integer(const Setting& s, int lo, int hi) {
  if (defaulted(s, std::to_string(static_cast<long long>(s.fallback)))) return static_cast<int>(s.fallback);
  const toml::node& n = require(s);
  const auto* i = n.as_integer();
  const std::string allowed = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!i) fail(s, "= " + show(n) + ": wrong type, expected an integer in " + allowed);
  if (i->get() < lo || i->get() > hi) fail(s, "= " + show(n) + ": out of range, allowed " + allowed);
  record(s, std::to_string(i->get()), false);
  return static_cast<int>(i->get());
}

int Section::integer_or(const Setting& s, int fallback) {
  if (!has(s.key)) {
    used_.insert(s.key);
    record(s, std::to_string(fallback), true);
    return fallback;
  }
  return integer(s);
}

bool Section::boolean(const Setting& s) {
  if (defaulted(s, s.fallback != 0.0 ? "true" : "false")) return s.fallback != 0.0;
  const toml::node& n = require(s);
  const auto* b = n.as_boolean();
  if (!b) fail(s, "= " + show(n) + ": wrong type, expected true or false");
  record(s, b->get() ? "true" : "false", false);
  return b->get();
}

std::string Section::text(const Setting& s) {
  const std::optional<std::string> fallback = quoted_default(s);
  if (!has(s.key) && fallback) {
    used_.insert(s.key);
    record(s, quoted(*fallback), true);
    return *fallback;
  }
  const toml::node& n = require(s);
  const auto* t = n.as_string();
  if (!t) fail(s, "= " + show(n) + ": wrong type, expected a string");
  record(s, quoted(t->get()), false);
  return t->get();
}

std::string Section::choice(const Setting& s) {
  const std::string v = text(s);
  const std::vector<std::string> allowed = words(s.choices);
  for (const auto& a : allowed)
    if (a == v) return v;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + quoted(a);
  fail(s, "= \"" + v + "\": not allowed, expected one of " + list);
}

std::vector<double> Section::numbers(const Setting& s, std::size_t min_len, std::size_t max_len) {
  if (!has(s.key) && !std::isnan(s.fallback)) {
    const std::vector<double> fallback(max_len, s.fallback);
    used_.insert(s.key);
    record(s, list_text(fallback), true);
    return fallback;
  }
  const toml::node& n = require(s);
  const auto* a = n.as_array();
  if (!a) fail(s, "= " + show(n) + ": wrong type, expected an array of numbers");
  if (a->size() < min_len || a->size() > max_len)
    fail(s, "has " + std::to_string(a->size()) + " entries, allowed " + std::to_string(min_len) + ".." +
                std::to_string(max_len));
  std::vector<double> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& e = *a->get(i);
    const std::optional<double> v = as_number(e);
    const std::string where = "[" + std::to_string(i) + "] = " + show(e);
    if (!v) fail(s, where + ": wrong type, expected a number");
    if (!s.range.contains(*v)) fail(s, where + ": out of range, allowed " + s.range.text());
    out.push_back(*v);
  }
  record(s, list_text(out), false);
  return out;
}

std::vector<std::vector<double>> Section::rows(const Setting& s, std::size_t min_rows, std::size_t max_rows) {
  const toml::node& n = require(s);
  const auto* a = n.as_array();
  if (!a) fail(s, "= " + show(n) + ": wrong type, expected an array of arrays of numbers");
  if (a->size() < min_rows || a->size() > max_rows)
    fail(s, "has " + std::to_string(a->size()) + " rows, allowed " + std::to_string(min_rows) + ".." +
                std::to_string(max_rows));
  std::vector<std::vector<double>> out;
  std::string text = "[";
  for (std::size_t i = 0; i < a->size(); ++i) {
    const auto* row = a->get(i)->as_array();
    if (!row) fail(s, "[" + std::to_string(i) + "] = " + show(*a->get(i)) + ": expected an array of numbers");
    std::vector<double> r;
    for (std::size_t j = 0; j < row->size(); ++j) {
      const toml::node& e = *row->get(j);
      const std::optional<double> v = as_number(e);
      if (!v || !std::isfinite(*v))
        fail(s, "[" + std::to_string(i) + "][" + std::to_string(j) + "] = " + show(e) + ": expected a finite number");
      r.push_back(*v);
    }
    text += (i ? ", " : "") + list_text(r);
    out.push_back(std::move(r));
  }
  record(s, text + "]", false);
  return out;
}

Section Section::table(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) throw ConfigError(file_ + ": missing required key " + key_path(key));
  const auto* t = n->as_table();
  if (!t) fail(key, "= " + show(*n) + ": wrong type, expected a table [" + key_path(key) + "]");
  return Section(*t, key_path(key), file_, values_);
}

std::optional<Section> Section::optional_table(const std::string& key) {
  if (!has(key)) {
    used_.insert(key);
    return std::nullopt;
  }
  return table(key);
}

std::vector<Section> Section::tables(const std::string& key, std::size_t min_len, std::size_t max_len) {
  const toml::node* n = get(key);
  if (!n) throw ConfigError(file_ + ": missing required key " + key_path(key));
  const auto* a = n->as_array();
  if (!a || !a->is_array_of_tables())
    fail(key, "= " + show(*n) + ": wrong type, expected an array of tables [[" + key_path(key) + "]]");
  if (a->size() < min_len || a->size() > max_len)
    fail(key, "has " + std::to_string(a->size()) + " entries, allowed " + std::to_string(min_len) + ".." +
                  std::to_string(max_len));
  std::vector<Section> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node* n_i = a->get(i);
    const toml::table* t = n_i ? n_i->as_table() : nullptr;
    if (!t) fail(key, "[" + std::to_string(i) + "]: expected a table");
    out.push_back(Section(*t, key_path(key) + "[" + std::to_string(i) + "]", file_, values_));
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
