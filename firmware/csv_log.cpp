#include "firmware/csv_log.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace ema::firmware {

CsvLog::CsvLog(const std::string& path, int axes, int coils) : path_(path), axes_(axes), coils_(coils) {
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw std::runtime_error("cannot open log file " + path + ": " + std::strerror(errno));
  std::fputs("t_s", f_);
  // Column stems and units: y{k}_m, yd{k}_m, ... (README.md, section Run log).
  const char* const stems[] = {"y", "yhat", "yd", "e", "v", "vhat", "vf", "vfhat", "u", "uraw"};
  const char* const units[] = {"m", "m", "m", "m", "mps", "mps", "mps", "mps", "tpm", "tpm"};
  for (int c = 0; c < 10; ++c)
    for (int k = 0; k < axes_; ++k) std::fprintf(f_, ",%s%d_%s", stems[c], k, units[c]);
  std::fputs(",sat,authority_ok,state,faults", f_);
  for (int j = 0; j < coils_; ++j) std::fprintf(f_, ",i%d_a", j);
  std::fputc('\n', f_);
}

CsvLog::~CsvLog() {
  if (f_) std::fclose(f_);
}

void CsvLog::write_axes(const control::AxisVector& v) {
  for (int k = 0; k < axes_; ++k) std::fprintf(f_, ",%.9g", v[k]);
}

void CsvLog::write_empty_axes() {
  for (int k = 0; k < axes_; ++k) std::fputc(',', f_);
}

void CsvLog::write(const LogRow& row) {
  const hal::TelemetryRecord& r = row.record;
  const PlantTruth* truth = row.truth ? &*row.truth : nullptr;
  // A truth column without a truth is empty.
  auto truth_column = [this, truth](auto value_of) {
    if (truth) write_axes(value_of(*truth));
    else write_empty_axes();
  };
  using V = control::AxisVector;
  std::fprintf(f_, "%.6f", control::to_seconds(r.t_ns));
  truth_column([](const PlantTruth& t) -> V { return t.position_m; });
  write_axes(r.y_m);
  write_axes(r.yd_m);
  truth_column([&r](const PlantTruth& t) -> V { return r.yd_m - t.position_m; });
  truth_column([](const PlantTruth& t) -> V { return t.velocity_mps; });
  write_axes(r.vhat_mps);
  truth_column([](const PlantTruth& t) -> V { return t.flow_mps; });
  write_axes(r.vfhat_mps);
  write_axes(r.u_tpm);
  write_axes(r.uraw_tpm);
  std::fprintf(f_, ",%d,%d,%u,%u", r.saturated ? 1 : 0, r.authority_ok ? 1 : 0, static_cast<unsigned>(r.state),
               static_cast<unsigned>(r.fault_flags));
  for (int j = 0; j < coils_; ++j) std::fprintf(f_, ",%.6g", r.current_a[j]);
  std::fputc('\n', f_);
  ++rows_;
}

void CsvLog::close() {
  if (!f_) return;
  const bool bad = std::ferror(f_) != 0;
  const int rc = std::fclose(f_);
  f_ = nullptr;
  if (bad || rc != 0) throw std::runtime_error("writing log file " + path_ + " failed");
}

}  // namespace ema::firmware
