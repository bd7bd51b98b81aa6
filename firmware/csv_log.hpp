// The run log: one CSV row per cycle, columns documented in README.md.
#pragma once

#include "firmware/sim_session.hpp"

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

  void write(const SimSample& s);
  /// Flushes and closes; throws std::runtime_error if the data could not be written completely.
  void close();

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
  int axes_;
  int coils_;
};

}  // namespace ema::firmware
