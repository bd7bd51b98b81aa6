#include "firmware/system_check/clock_check.hpp"

#include <sys/timex.h>

#include <string>

namespace ema::firmware::system_check {

ClockState read_clock_state() {
  timex tx{};
  tx.modes = 0;  // read only
  const int state = ::adjtimex(&tx);
  ClockState s;
  s.synchronised = state >= 0 && state != TIME_ERROR && (tx.status & STA_UNSYNC) == 0;
  s.max_error_us = tx.maxerror;
  s.est_error_us = tx.esterror;
  return s;
}

CheckLine check_clock_sync(const ClockState& state, bool required) {
  CheckLine l;
  l.name = "clock discipline";
  l.found = state.synchronised ? "synchronised (adjtimex: max error " + std::to_string(state.max_error_us) +
                                     " us, estimated error " + std::to_string(state.est_error_us) + " us)"
                               : std::string("unsynchronised (adjtimex: TIME_ERROR or STA_UNSYNC)");
  if (!required) {
    l.expected = "nothing (runtime.require_clock_sync = false)";
    return l;
  }
  l.expected = "synchronised (runtime.require_clock_sync = true)";
  if (!state.synchronised) {
    l.outcome = Outcome::kFail;
    l.fix = "run a clock discipline (systemd-timesyncd, chrony, or linuxptp for PTP) and wait for it to lock "
            "(timedatectl timesync-status, chronyc tracking)";
  }
  return l;
}

}  // namespace ema::firmware::system_check
