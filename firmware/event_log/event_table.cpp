#include "firmware/event_log/event_table.hpp"

#include <time.h>

#include <cinttypes>
#include <cstdio>
#include <cstring>

namespace ema::firmware {
namespace {

std::string utc_text(std::int64_t utc_ns) {
  const time_t s = static_cast<time_t>(utc_ns / 1'000'000'000);
  struct tm tm {};
  ::gmtime_r(&s, &tm);
  char buf[96];  // room for any int the fields could hold
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>((utc_ns / 1'000'000) % 1000));
  return buf;
}

/// Names and units of fig1..fig3 of a fault, as loop_events.cpp fills them.
struct FigureNames {
  const char* subject;
  const char* code;
  const char* fig[3];
};
constexpr FigureNames kFaultFigures[] = {
    {"driver-heartbeat", nullptr, {"since its last heartbeat [s]", nullptr, nullptr}},
    {"driver-emergency", "emergency code", {nullptr, nullptr, nullptr}},
    {"driver-not-operational", "NMT state", {nullptr, nullptr, nullptr}},
    {"bus", "bus-off 1 | interface down 2", {nullptr, nullptr, nullptr}},
    {"foreign-sender", "CAN identifier", {"frames [1]", nullptr, nullptr}},
    {"e2e", "rejections in total", {"bucket level [1]", "threshold [1]", nullptr}},
    {"position-stale", nullptr, {"since the last measurement [s]", "timeout [s]", nullptr}},
    {"position-frozen", nullptr, {"repeated frames [1]", "threshold [1]", nullptr}},
    {"position-non-finite", nullptr, {"x [m]", "y [m]", "z [m]"}},
    {"position-outside-workspace", nullptr, {"x [m]", "y [m]", "z [m]"}},
    {"estimator", "starved 1 | diverged 2", {"measurement age [s]", "position sigma [m]", "NIS [1]"}},
};

const FigureNames* names_of(const EventRow& r) {
  if (r.kind != "fault") return nullptr;
  for (const auto& n : kFaultFigures)
    if (r.subject == n.subject) return &n;
  return nullptr;
}

}  // namespace

std::string format_figures(const EventRow& r) {
  std::string out;
  char buf[96];
  const auto add = [&out](const char* text) {
    if (!out.empty()) out += ", ";
    out += text;
  };
  const FigureNames* n = names_of(r);
  if (r.node) {
    std::snprintf(buf, sizeof buf, "node %" PRId64, *r.node);
    add(buf);
  }
  // The code of config and stop rows is the file's size and the exit status (a settings row's count and a
  // reset's outcome are in its detail already).
  const char* code_name = n ? n->code
                          : r.kind == "config"   ? "bytes"
                          : r.kind == "stop"     ? "exit status"
                          : r.kind == "dropped"  ? "events"
                                                 : nullptr;
  if (r.code && code_name) {
    std::snprintf(buf, sizeof buf, "%s %" PRId64, code_name, *r.code);
    add(buf);
  }
  for (unsigned i = 0; i < 3; ++i) {
    if (!r.figure[i]) continue;
    const char* name = n && n->fig[i] ? n->fig[i] : "figure";
    std::snprintf(buf, sizeof buf, "%s %.6g", name, *r.figure[i]);
    add(buf);
  }
  return out;
}

std::string format_event_table(const std::vector<EventRow>& rows) {
  std::string out = "  seq run  loop time [s]  UTC                       kind      subject                     detail\n";
  char head[96];
  for (const EventRow& r : rows) {
    std::snprintf(head, sizeof head, "%5" PRId64 " %3" PRId64 " %14.6f  ", r.seq, r.run, static_cast<double>(r.t_ns) / 1e9);
    const auto padded = [](const std::string& s, std::size_t w) { return s + std::string(s.size() < w ? w - s.size() : 0, ' '); };
    const std::string figures = format_figures(r);
    out += head + utc_text(r.utc_ns) + "  " + padded(r.kind, 8) + "  " + padded(r.subject, 26) + "  " + r.detail +
           (figures.empty() ? "" : "; " + figures) + "\n";
  }
  return out;
}

}  // namespace ema::firmware
