#include "drivers/can/candump.hpp"

#include <cstdio>

namespace ema::drivers::can {

namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool valid_fd_len(std::size_t n) {
  return n <= 8 || n == 12 || n == 16 || n == 20 || n == 24 || n == 32 || n == 48 || n == 64;
}

}  // namespace

std::string format_candump(const Frame& f, double timestamp_s, std::string_view interface_name) {
  char head[64];
  std::snprintf(head, sizeof head, "(%.6f) ", timestamp_s);
  std::string out = head;
  out += interface_name;
  std::snprintf(head, sizeof head, " %03X%s", static_cast<unsigned>(f.id & 0x7FFU), f.fd ? "##1" : "#");
  out += head;
  for (std::size_t i = 0; i < f.len && i < f.data.size(); ++i) {
    std::snprintf(head, sizeof head, "%02X", f.data[i]);
    out += head;
  }
  return out;
}

std::optional<Frame> parse_candump(std::string_view line) {
  // "(timestamp) interface frame": the frame is the third whitespace-separated field.
  std::size_t pos = 0;
  for (int field = 0; field < 2; ++field) {
    pos = line.find(' ', pos);
    if (pos == std::string_view::npos) return std::nullopt;
    while (pos < line.size() && line[pos] == ' ') ++pos;
  }
  // Newer can-utils and python-can append a direction flag (" R" / " T") after the frame.
  std::string_view frame = line.substr(pos);
  frame = frame.substr(0, frame.find_first_of(" \t\r\n"));
  const std::size_t hash = frame.find('#');
  if (hash != 3) return std::nullopt;  // standard identifiers only
  Frame f;
  for (std::size_t i = 0; i < 3; ++i) {
    const int v = hex_value(frame[i]);
    if (v < 0) return std::nullopt;
    f.id = (f.id << 4) | static_cast<unsigned>(v);
  }
  if (f.id > 0x7FFU) return std::nullopt;
  std::string_view data = frame.substr(4);
  if (!data.empty() && data.front() == '#') {
    if (data.size() < 2 || hex_value(data[1]) < 0) return std::nullopt;
    f.fd = true;
    data.remove_prefix(2);
  }
  if (!data.empty() && (data.front() == 'R' || data.front() == 'r')) return std::nullopt;
  if (data.size() % 2 != 0) return std::nullopt;
  const std::size_t n = data.size() / 2;
  if (n > (f.fd ? kFdMaxLen : kClassicMaxLen) || (f.fd && !valid_fd_len(n))) return std::nullopt;
  for (std::size_t i = 0; i < n; ++i) {
    const int hi = hex_value(data[2 * i]), lo = hex_value(data[2 * i + 1]);
    if (hi < 0 || lo < 0) return std::nullopt;
    f.data[i] = static_cast<std::uint8_t>(hi * 16 + lo);
  }
  f.len = static_cast<std::uint8_t>(n);
  return f;
}

}  // namespace ema::drivers::can
