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
  const char* const stems[] = {"y", "yd", "e", "v", "vhat", "vf", "vfhat", "u", "uraw"};
  const char* const units[] = {"m", "m", "m", "mps", "mps", "mps", "mps", "tpm", "tpm"};
  for (int c = 0; c < 9; ++c)
    for (int k = 0; k < axes_; ++k) std::fprintf(f_, ",%s%d_%s", stems[c], k, units[c]);
  std::fputs(",sat,authority_ok,state,faults", f_);
  for (int j = 0; j < coils_; ++j) std::fprintf(f_, ",i%d_a", j);
  std::fputc('\n', f_);
}

CsvLog::~CsvLog() {
  if (f_) std::fclose(f_);
}

void CsvLog::write(const SimSample& s) {
  const hal::TelemetryRecord& r = s.record;
  std::fprintf(f_, "%.6f", control::to_seconds(r.t_ns));
  const control::AxisVector e = r.yd_m - s.y_true_m;
  const control::AxisVector* cols[] = {&s.y_true_m, &r.yd_m,       &e,        &s.v_true_mps, &r.vhat_mps,
                                       &s.vf_true_mps, &r.vfhat_mps, &r.u_tpm,  &r.uraw_tpm};
  for (const control::AxisVector* c : cols)
    for (int k = 0; k < axes_; ++k) std::fprintf(f_, ",%.9g", (*c)[k]);
  std::fprintf(f_, ",%d,%d,%u,%u", r.saturated ? 1 : 0, r.authority_ok ? 1 : 0, static_cast<unsigned>(r.state),
               static_cast<unsigned>(r.fault_flags));
  for (int j = 0; j < coils_; ++j) std::fprintf(f_, ",%.6g", r.current_a[j]);
  std::fputc('\n', f_);
}

void CsvLog::close() {
  if (!f_) return;
  const bool bad = std::ferror(f_) != 0;
  const int rc = std::fclose(f_);
  f_ = nullptr;
  if (bad || rc != 0) throw std::runtime_error("writing log file " + path_ + " failed");
}

}  // namespace ema::firmware
