// The run log: one CSV row per cycle, columns documented in README.md (section Run log).
#pragma once

#include "firmware/log_row.hpp"

#include <cstdint>
#include <cstdio>
#include <string>

namespace ema::firmware {

class CsvLog {
 public:
  /// Opens path for writing; throws std::runtime_error naming the path on failure.
  CsvLog(const std::string& path, int axes, int coils);
  ~CsvLog();
  CsvLog(const CsvLog&) = delete;
  CsvLog& operator=(const CsvLog&) = delete;

  /// One row. The columns of the plant's truth (y, e, v, vf) are empty when row.truth is.
  void write(const LogRow& row);
  /// Rows written so far (the header not counted).
  std::uint64_t rows() const { return rows_; }
  /// Flushes and closes; throws std::runtime_error if the data could not be written completely.
  void close();

 private:
  void write_axes(const control::AxisVector& v);
  void write_empty_axes();

  std::FILE* f_ = nullptr;
  std::string path_;
  int axes_;
  int coils_;
  std::uint64_t rows_ = 0;
};

}  // namespace ema::firmware
