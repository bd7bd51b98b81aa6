// RecordWriter that writes the loop's telemetry as the run-log CSV of firmware/csv_log.hpp, on the logger
// thread. Header-only so that ema_rt itself does not depend on ema_firmware: whoever includes this links
// ema_firmware.
#pragma once

#include "firmware/csv_log.hpp"
#include "firmware/rt/telemetry_logger.hpp"
#include "hal/telemetry.hpp"

namespace ema::firmware::rt {

/// On the board there is no plant truth: the CSV's truth columns stay empty, and yhat, vhat and vfhat carry
/// what the controller knew.
class CsvRecordWriter final : public RecordWriter<hal::TelemetryRecord> {
 public:
  explicit CsvRecordWriter(CsvLog& log) : log_(log) {}
  /// Logger thread only (CsvLog formats with stdio).
  void write(const hal::TelemetryRecord& r) override {
    row_.record = r;
    log_.write(row_);
  }

 private:
  CsvLog& log_;
  LogRow row_;  ///< truth stays empty
};

}  // namespace ema::firmware::rt
