#include "tools/emactl/step_response.hpp"

#include <algorithm>
#include <cmath>

namespace ema::tools::emactl {
namespace {

/// First time the normalised response x(t) = (i - from) / (to - from) crosses level, interpolated.
std::optional<double> crossing(const std::vector<CurrentSample>& s, double from_a, double step_a, double level) {
  double prev_t = 0.0, prev_x = 0.0;  // at the command the current is at from_a
  for (const CurrentSample& c : s) {
    const double x = (c.current_a - from_a) / step_a;
    if (x >= level) {
      const double dx = x - prev_x;
      return dx > 0 ? prev_t + (level - prev_x) / dx * (c.t_s - prev_t) : c.t_s;
    }
    prev_t = c.t_s;
    prev_x = x;
  }
  return std::nullopt;
}

}  // namespace

StepResponse step_response(const std::vector<CurrentSample>& s, double from_a, double to_a) {
  StepResponse r;
  r.samples = static_cast<int>(s.size());
  if (s.empty()) return r;
  const double step_a = to_a - from_a;
  const std::size_t tail = std::max<std::size_t>(1, s.size() / 4);
  double sum = 0.0;
  for (std::size_t i = s.size() - tail; i < s.size(); ++i) sum += s[i].current_a;
  r.final_a = sum / static_cast<double>(tail);
  r.steady_error_a = r.final_a - to_a;
  for (std::size_t i = 1; i < s.size(); ++i) r.resolution_s = std::max(r.resolution_s, s[i].t_s - s[i - 1].t_s);
  if (step_a == 0.0) return r;
  const auto t10 = crossing(s, from_a, step_a, 0.1), t90 = crossing(s, from_a, step_a, 0.9);
  if (t10 && t90) r.rise_time_s = *t90 - *t10;
  double peak = 0.0;
  for (const CurrentSample& c : s) peak = std::max(peak, (c.current_a - r.final_a) / step_a);
  r.overshoot = peak;
  return r;
}

}  // namespace ema::tools::emactl
