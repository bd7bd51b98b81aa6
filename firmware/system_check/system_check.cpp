#include "firmware/system_check/system_check.hpp"

#include "firmware/system_check/can_link_check.hpp"
#include "firmware/system_check/clock_check.hpp"
#include "firmware/system_check/cpu_check.hpp"
#include "firmware/system_check/io_check.hpp"
#include "firmware/system_check/kernel_check.hpp"
#include "firmware/system_check/limits_check.hpp"

namespace ema::firmware::system_check {

std::vector<CheckLine> check_system(const ControllerConfig& cfg, const std::string& root) {
  std::vector<CheckLine> lines;
  lines.push_back(check_preempt_rt(root, running_kernel_version()));
  const ProcessFacts process = read_process_facts(root);
  lines.push_back(check_rt_priority(process, cfg.runtime));
  lines.push_back(check_memlock(process, cfg.runtime));
  lines.push_back(check_dma_latency(root, cfg.runtime));
  lines.push_back(check_cpu_isolation(root, cfg.runtime, process.cpus_allowed));
  lines.push_back(check_governor(root, loop_cpus(root, cfg.runtime, process.cpus_allowed)));
  for (CheckLine& l : check_can_link(read_can_link(cfg.can.link.interface_name), cfg.can.link))
    lines.push_back(std::move(l));
  lines.push_back(check_joystick(cfg.joystick));
  lines.push_back(check_position_port(cfg.can.position_bind, cfg.can.position_port));
  lines.push_back(check_clock_sync(read_clock_state(), cfg.runtime.require_clock_sync));
  return lines;
}

std::string format_report(const std::vector<CheckLine>& lines) {
  std::string s;
  for (const CheckLine& l : lines) s += format_line(l) + "\n";
  return s + format_tally(tally(lines)) + "\n";
}

}  // namespace ema::firmware::system_check
