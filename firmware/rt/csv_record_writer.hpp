// RecordWriter that writes the loop's telemetry as the run-log CSV of firmware/csv_log.hpp, on the logger
// thread. Header-only so that ema_rt itself does not depend on ema_firmware: whoever includes this links
// ema_firmware.
#pragma once

#include "firmware/csv_log.hpp"
#include "firmware/rt/telemetry_logger.hpp"
#include "hal/telemetry.hpp"

namespace ema::firmware::rt {

/// On the board there is no plant truth. The CSV keeps its columns, and its "true" columns carry what the
/// controller knew: y = the position the law used, v = the velocity estimate, vf = the flow estimate (so
/// e = y_d - y is the tracking error the controller saw).
class CsvRecordWriter final : public RecordWriter<hal::TelemetryRecord> {
 public:
  explicit CsvRecordWriter(CsvLog& log) : log_(log) {}
  /// Logger thread only (CsvLog formats with stdio).
  void write(const hal::TelemetryRecord& r) override {
    sample_.record = r;
    sample_.y_true_m = r.y_m;
    sample_.v_true_mps = r.vhat_mps;
    sample_.vf_true_mps = r.vfhat_mps;
    log_.write(sample_);
  }

 private:
  CsvLog& log_;
  SimSample sample_;
};

}  // namespace ema::firmware::rt
