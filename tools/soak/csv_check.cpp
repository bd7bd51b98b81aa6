#include "tools/soak/csv_check.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

namespace ema::soak {
namespace {

bool in_ranges(const CycleRanges* r, std::int64_t row) {
  if (!r) return false;
  for (const auto& [first, last] : *r)
    if (row >= first && row <= last) return true;
  return false;
}

/// The header firmware/csv_log.cpp writes, derived here from README.md's Run log section: t_s, then ten
/// quantities of one column per axis, sat, authority_ok, state, faults, one current per coil.
std::string expected_header(int axes, int coils) {
  const char* const stems[] = {"y", "yhat", "yd", "e", "v", "vhat", "vf", "vfhat", "u", "uraw"};
  const char* const units[] = {"m", "m", "m", "m", "mps", "mps", "mps", "mps", "tpm", "tpm"};
  std::string h = "t_s";
  for (int q = 0; q < 10; ++q)
    for (int k = 0; k < axes; ++k) h += std::string(",") + stems[q] + std::to_string(k) + "_" + units[q];
  h += ",sat,authority_ok,state,faults";
  for (int j = 0; j < coils; ++j) h += ",i" + std::to_string(j) + "_a";
  return h;
}

}  // namespace

std::optional<Violation> check_csv(const std::string& path, const CsvExpectation& e) {
  const auto fail = [&](std::int64_t row, std::string what) {
    return Violation{"csv", row, static_cast<double>(row) * e.period_s, path + ": " + std::move(what)};
  };
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "r"), &std::fclose);
  if (!f) return fail(-1, std::string("cannot open: ") + std::strerror(errno));
  struct Line {  // getline()'s buffer, reused for every row
    char* p = nullptr;
    std::size_t cap = 0;
    ~Line() { std::free(p); }
  } buf;
  const auto next_line = [&]() { return ::getline(&buf.p, &buf.cap, f.get()); };
  const std::string header = expected_header(e.axes, e.coils);
  ssize_t n = next_line();
  char*& line = buf.p;
  if (n <= 0 || std::string(line, static_cast<std::size_t>(n)) != header + "\n")
    return fail(-1, "header is not \"" + header + "\"");
  const int columns = 1 + 10 * e.axes + 4 + e.coils;
  // Columns whose value an injected NaN may be: vhat (the 6th quantity) and uraw (the 10th).
  const auto vhat_column = [&](int c) { return c >= 1 + 5 * e.axes && c < 1 + 6 * e.axes; };
  const auto uraw_column = [&](int c) { return c >= 1 + 9 * e.axes && c < 1 + 10 * e.axes; };
  std::int64_t row = 0;
  while ((n = next_line()) > 0) {
    if (line[n - 1] != '\n') return fail(row, "torn row (no newline at the end of the file)");
    line[n - 1] = '\0';
    char* p = line;
    for (int c = 0; c < columns; ++c) {
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      const char sep = c + 1 < columns ? ',' : '\0';
      if (end == p || *end != sep)
        return fail(row, "column " + std::to_string(c + 1) + " of " + std::to_string(columns) + " is not a number: \"" +
                             std::string(p, std::strcspn(p, ",")) + "\"");
      if (!std::isfinite(v) && !(vhat_column(c) && in_ranges(e.vhat_exempt, row)) &&
          !(uraw_column(c) && in_ranges(e.uraw_exempt, row)))
        return fail(row, "column " + std::to_string(c + 1) + " is " + std::to_string(v));
      if (c == 0 && std::abs(v - static_cast<double>(row) * e.period_s) > 0.6e-6)
        return fail(row, "t_s = " + std::to_string(v) + ", expected " + std::to_string(static_cast<double>(row) * e.period_s));
      p = end + (sep ? 1 : 0);
    }
    ++row;
  }
  if (std::ferror(f.get())) return fail(row, std::string("read error: ") + std::strerror(errno));
  if (row != e.rows) return fail(row, std::to_string(row) + " rows, expected " + std::to_string(e.rows) + " (the cycles)");
  return std::nullopt;
}

}  // namespace ema::soak
