// A clock the simulation advances by hand: runs are deterministic and as fast as the CPU allows.
#pragma once

#include "hal/clock.hpp"

namespace ema::sim {

class VirtualClock final : public hal::Clock {
 public:
  std::int64_t now_ns() const override { return now_ns_; }
  void set_ns(std::int64_t t_ns) { now_ns_ = t_ns; }

 private:
  std::int64_t now_ns_ = 0;
};

}  // namespace ema::sim
