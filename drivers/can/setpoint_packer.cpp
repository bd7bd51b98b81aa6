#include "drivers/can/setpoint_packer.hpp"

#include <cmath>

namespace ema::drivers::can {

SetpointPacker::SetpointPacker(const CanLinkConfig& config)
    : coil_count_(static_cast<int>(config.coils.size())),
      fd_(config.fd),
      scale_a_per_count_(config.current_scale_a_per_count) {}

bool SetpointPacker::pack(const control::CoilVector& current_a, CycleFrames& out) {
  if (current_a.size() != coil_count_) return false;
  for (int k = 0; k < coil_count_; ++k) {
    if (!std::isfinite(current_a[k])) return false;
  }
  std::array<std::int16_t, kMaxCoils> counts{};
  for (int k = 0; k < coil_count_; ++k) {
    bool clamped = false;
    counts[static_cast<std::size_t>(k)] = current_to_counts(current_a[k], scale_a_per_count_, &clamped);
    if (clamped) ++clamped_;
  }
  pack_counts(counts, out);
  return true;
}

void SetpointPacker::pack_zero(CycleFrames& out) { pack_counts({}, out); }

void SetpointPacker::pack_counts(const std::array<std::int16_t, kMaxCoils>& counts, CycleFrames& out) {
  out.count = 0;
  if (fd_) {
    SetpointFd m;
    m.current_counts = counts;
    m.counter = counter_;
    out.frames[static_cast<std::size_t>(out.count++)] = encode(m);
  } else {
    const int groups = (coil_count_ + kCoilsPerGroup - 1) / kCoilsPerGroup;
    for (int g = 0; g < groups; ++g) {
      SetpointGroup m;
      m.group = g + 1;
      for (int j = 0; j < kCoilsPerGroup; ++j) {
        m.current_counts[static_cast<std::size_t>(j)] = counts[static_cast<std::size_t>(kCoilsPerGroup * g + j)];
      }
      m.counter = counter_;
      out.frames[static_cast<std::size_t>(out.count++)] = encode(m);
    }
  }
  // SYNC last: drivers apply what arrived before it with the same counter.
  out.frames[static_cast<std::size_t>(out.count++)] = encode(Sync{counter_});
  counter_ = e2e_next_counter(counter_);
}

}  // namespace ema::drivers::can
