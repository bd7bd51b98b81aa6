#include "firmware/system_check/cpu_check.hpp"

#include "firmware/system_check/sysfs.hpp"

#include <algorithm>

namespace ema::firmware::system_check {
namespace {

std::vector<int> cpu_list_file(const std::string& root, const char* name) {
  const auto text = read_first_line(root, std::string("/sys/devices/system/cpu/") + name);
  if (!text) return {};
  return parse_cpu_list(*text).value_or(std::vector<int>{});
}

bool contains(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }

}  // namespace

CheckLine check_cpu_isolation(const std::string& root, const RuntimeConfig& r, const std::vector<int>& allowed) {
  CheckLine l;
  l.name = "cpu isolation";
  const std::vector<int> online = cpu_list_file(root, "online");
  const std::vector<int> isolated = cpu_list_file(root, "isolated");
  l.found = "online CPUs " + format_cpu_list(online) + ", isolated " + format_cpu_list(isolated) +
            (allowed.empty() ? std::string() : ", this process may use " + format_cpu_list(allowed));
  if (r.cpu < 0) {
    l.expected = "nothing (runtime.cpu = -1: the affinity is left alone)";
    if (!isolated.empty()) {
      l.outcome = Outcome::kWarn;
      l.found += ": the isolated CPUs are left unused, the loop shares the others";
      l.fix = "runtime.cpu = " + std::to_string(isolated.front());
    }
    return l;
  }
  const std::string cpu = std::to_string(r.cpu);
  l.expected = "CPU " + cpu + " online, allowed and isolated (runtime.cpu = " + cpu + ")";
  if (!contains(online, r.cpu) || (!allowed.empty() && !contains(allowed, r.cpu))) {
    l.outcome = Outcome::kFail;
    l.found += ": the affinity to CPU " + cpu + " would be refused";
    l.fix = "runtime.cpu = one of " + format_cpu_list(allowed.empty() ? online : allowed) +
            " (or widen the service's CPUAffinity=/AllowedCPUs=)";
    return l;
  }
  if (!contains(isolated, r.cpu)) {
    l.outcome = Outcome::kWarn;
    l.found += ": CPU " + cpu + " is not isolated, other tasks run on it";
    l.fix = "isolcpus=" + cpu + " nohz_full=" + cpu + " rcu_nocbs=" + cpu + " on the kernel command line";
  }
  return l;
}

std::vector<int> loop_cpus(const std::string& root, const RuntimeConfig& r, const std::vector<int>& allowed) {
  if (r.cpu >= 0) return {r.cpu};
  return allowed.empty() ? cpu_list_file(root, "online") : allowed;
}

CheckLine check_governor(const std::string& root, const std::vector<int>& cpus) {
  CheckLine l;
  l.name = "cpu governor";
  l.expected = "performance on CPU " + format_cpu_list(cpus) + " (the loop's)";
  std::vector<int> slow;
  std::string found;
  int with_cpufreq = 0;
  for (int c : cpus) {
    const std::string dir = "/sys/devices/system/cpu/cpu" + std::to_string(c) + "/cpufreq/scaling_governor";
    const auto governor = read_first_line(root, dir);
    if (!governor) continue;
    ++with_cpufreq;
    found += std::string(found.empty() ? "" : ", ") + "CPU " + std::to_string(c) + " " + *governor;
    if (*governor != "performance") slow.push_back(c);
  }
  if (with_cpufreq == 0) {
    l.found = "no cpufreq on CPU " + format_cpu_list(cpus) + ": the kernel does not scale their frequency";
    return l;
  }
  l.found = found;
  if (!slow.empty()) {
    l.outcome = Outcome::kWarn;
    l.found += ": the frequency changes under the loop";
    l.fix = "cpupower frequency-set -g performance, or echo performance > "
            "/sys/devices/system/cpu/cpu" + std::to_string(slow.front()) + "/cpufreq/scaling_governor (each CPU " +
            format_cpu_list(slow) + ")";
  }
  return l;
}

}  // namespace ema::firmware::system_check
