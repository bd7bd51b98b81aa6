// emactl coil-test and wiring-check: energize one coil at a time (coil_probe.hpp) and report.
#pragma once

#include "tools/emactl/context.hpp"
#include "tools/emactl/energizer.hpp"

namespace ema::tools::emactl {

struct CoilTestOptions {
  int coil = 0;
  double current_a = 0.2;
  double duration_s = 1.0;  ///< [s] hold at the test current
  EnergizeLimits limits;
};

int run_coil_test(const Context& ctx, const CoilTestOptions& o);
/// Every coil in turn at o.current_a (o.coil unused).
int run_wiring_check(const Context& ctx, const CoilTestOptions& o);

}  // namespace ema::tools::emactl
