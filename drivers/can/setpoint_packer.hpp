// Builds one cycle's setpoint frames and the SYNC that makes every driver apply them together.
#pragma once

#include "control/types.hpp"
#include "drivers/can/can_link_config.hpp"
#include "drivers/can/protocol.hpp"

#include <array>
#include <cstdint>

namespace ema::drivers::can {

/// Setpoint frames (classic: one per group of four coils; FD: one) followed by the SYNC.
struct CycleFrames {
  std::array<Frame, kSetpointGroups + 1> frames{};
  int count = 0;
};

class SetpointPacker {
 public:
  /// config must have passed validate().
  explicit SetpointPacker(const CanLinkConfig& config);

  /// Packs current_a (one entry per configured coil [A]) with this cycle's alive counter and advances
  /// the counter. Currents beyond the 12-bit range are saturated (counted in clamped()). Returns false
  /// and packs nothing when a current is not finite or the vector has the wrong size. Called every cycle
  /// from the real-time thread; does not allocate.
  bool pack(const control::CoilVector& current_a, CycleFrames& out);

  /// Zero current for every coil (the safe state), with the next counter. Does not allocate.
  void pack_zero(CycleFrames& out);

  int coil_count() const { return coil_count_; }
  std::uint8_t next_counter() const { return counter_; }
  std::uint64_t clamped() const { return clamped_; }

 private:
  void pack_counts(const std::array<std::int16_t, kMaxCoils>& counts, CycleFrames& out);

  int coil_count_;
  bool fd_;
  double scale_a_per_count_;
  std::uint8_t counter_ = 0;
  std::uint64_t clamped_ = 0;
};

}  // namespace ema::drivers::can
