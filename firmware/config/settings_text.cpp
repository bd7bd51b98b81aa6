#include "firmware/config/settings_text.hpp"

#include <cmath>

namespace ema::firmware {
namespace {

std::string kind_text(const Setting& s) {
  switch (s.kind) {
    case SettingKind::kNumber: return "number";
    case SettingKind::kInteger: return "integer";
    case SettingKind::kBoolean: return "boolean";
    case SettingKind::kText: return "string";
    case SettingKind::kChoice: return "word";
    case SettingKind::kNumberList: return "list of numbers";
    case SettingKind::kMatrix: return "rows of numbers";
    case SettingKind::kTable: return "table";
    case SettingKind::kTables: return "tables";
  }
  return "";
}

std::string default_text(const Setting& s) {
  if (s.default_note) return s.default_note;
  if (s.required()) return "required";
  if (s.kind == SettingKind::kBoolean) return s.fallback != 0.0 ? "true" : "false";
  if (std::isinf(s.fallback)) return s.fallback > 0 ? "inf (never)" : "-inf";
  const std::string v = number_text(s.fallback);
  return s.kind == SettingKind::kNumberList ? v + " each" : v;
}

std::string range_text(const Setting& s) {
  if (s.range_note) return s.range_note;
  switch (s.kind) {
    case SettingKind::kBoolean: return "true, false";
    case SettingKind::kText: return "";
    case SettingKind::kChoice: {
      std::string out = "`";
      for (const char* c = s.choices; *c; ++c) out += *c == '|' ? std::string("`, `") : std::string(1, *c);
      return out + "`";
    }
    case SettingKind::kInteger: {
      const auto lo = static_cast<long long>(s.range.lo), hi = static_cast<long long>(s.range.hi);
      return std::to_string(lo) + ".." + std::to_string(hi);
    }
    default: return s.range.text();
  }
}

/// A cell: '|' would end it.
std::string cell(std::string v) {
  std::string out;
  for (const char c : v) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

}  // namespace

std::string settings_markdown(std::span<const Setting* const> settings) {
  std::string out = "| key | kind | default | allowed | unit | meaning |\n| --- | --- | --- | --- | --- | --- |\n";
  for (const Setting* s : settings) {
    out += "| `" + s->path() + "` | " + kind_text(*s) + " | " + cell(default_text(*s)) + " | " + cell(range_text(*s)) +
           " | " + cell(s->unit) + " | " + cell(s->help) + " |\n";
  }
  return out;
}

std::string values_text(const std::vector<SettingValue>& values) {
  std::string out;
  for (const SettingValue& v : values) {
    out += "  " + v.path + " = " + v.value;
    if (v.setting && *v.setting->unit && v.setting->kind != SettingKind::kMatrix) out += std::string(" ") + v.setting->unit;
    if (v.defaulted) out += " (default)";
    out += "\n";
  }
  return out;
}

}  // namespace ema::firmware
