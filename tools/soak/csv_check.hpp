// The soak's check of a segment's run log (firmware/csv_log.hpp) read back from the file: the header as
// the writer documents it, every row whole (ends in a newline, one field per column, each a number), the
// time column one period a row from 0, as many rows as cycles, and no non-finite value outside the cycles
// whose injected fault is one (docs/soak.md, "The CSV").
#pragma once

#include "tools/soak/cycle_checker.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace ema::soak {

struct CsvExpectation {
  std::int64_t rows = 0;  ///< the cycles the segment ran
  double period_s = 1e-3;
  int axes = 1;
  int coils = 2;
  const CycleRanges* vhat_exempt = nullptr;  ///< rows whose vhat columns may be non-finite
  const CycleRanges* uraw_exempt = nullptr;  ///< rows whose uraw columns may be non-finite
};

/// Reads path row by row; the first thing wrong as a "csv" violation (cycle = the row's index).
std::optional<Violation> check_csv(const std::string& path, const CsvExpectation& expect);

}  // namespace ema::soak
