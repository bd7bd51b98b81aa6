#include "firmware/system_check/kernel_check.hpp"

#include "firmware/system_check/sysfs.hpp"

#include <sys/utsname.h>

namespace ema::firmware::system_check {

CheckLine check_preempt_rt(const std::string& root, const std::string& uname_version) {
  CheckLine l;
  l.name = "kernel";
  l.expected = "PREEMPT_RT (/sys/kernel/realtime = 1)";
  const std::optional<std::string> realtime = read_first_line(root, "/sys/kernel/realtime");
  const bool rt_file = realtime && *realtime == "1";
  const bool rt_version = uname_version.find("PREEMPT_RT") != std::string::npos;
  const std::string file_text = realtime ? "/sys/kernel/realtime = " + *realtime : "no /sys/kernel/realtime";
  const std::string version_text = "uname -v \"" + uname_version + "\"";
  if (rt_file || rt_version) {
    l.found = "PREEMPT_RT (" + file_text + ", " + version_text + ")";
    return l;
  }
  l.outcome = Outcome::kWarn;
  l.found = "not PREEMPT_RT (" + file_text + ", " + version_text +
            "): wake-up latency has millisecond spikes, the size of a 1 kHz period";
  l.fix = "boot a PREEMPT_RT kernel (Debian: linux-image-rt-arm64, linux-image-rt-armmp, linux-image-rt-amd64)";
  return l;
}

std::string running_kernel_version() {
  utsname u{};
  if (::uname(&u) != 0) return "unknown";
  return u.version;
}

}  // namespace ema::firmware::system_check
