// ema-canframe: the project's codec on the command line, for the cross-check against the DBC file with
// independent readers (drivers/tests/dbc_crosscheck.py).
//
//   ema-canframe encode FRAMES.log EXPECT.txt  encodes a fixed set of messages; writes the frames as a
//                                              candump log and, per frame, the signal values it meant
//   ema-canframe decode FRAMES.log             decodes every frame of a candump log and prints its
//                                              signals (or the decode error): the text form of
//                                              emactl decode (drivers/can/frame_signals.hpp), which
//                                              bench engineers use for CSV
// Signal lines read "MESSAGE_NAME Signal=value ..." with DBC names and physical values.
#include "drivers/can/candump.hpp"
#include "drivers/can/frame_signals.hpp"
#include "drivers/can/protocol.hpp"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace {

using namespace ema::drivers::can;

constexpr std::uint8_t kControllerId = 0x7F;

class Line {
 public:
  explicit Line(const std::string& name) : text_(name) {}
  Line& add(const std::string& signal, double value) {
    char buf[96];
    std::snprintf(buf, sizeof buf, " %s=%.10g", signal.c_str(), value);
    text_ += buf;
    return *this;
  }
  const std::string& str() const { return text_; }

 private:
  std::string text_;
};

// Error texts with '_' for ' ', so that every field stays one whitespace-separated token.
std::string token(std::string text) {
  for (char& c : text) c = c == ' ' ? '_' : c;
  return text;
}

std::string line_of(const FrameSignals& s) {
  if (!s.error.empty()) return s.message + " error=" + token(s.error);
  Line l(s.message);
  for (const auto& [name, value] : s.signals) l.add(name, value);
  return l.str();
}

/// "MESSAGE Signal=value ..." or "ID_xxx error=..." from the shared DBC view (frame_signals.hpp).
std::string decode_line(const Frame& f) { return line_of(frame_signals(f)); }

/// The line of a message as meant, not as decoded back.
template <class M>
std::string describe(const M& m) {
  FrameSignals s;
  ema::drivers::can::describe(m, s);
  return line_of(s);
}

int encode_set(const char* frames_path, const char* expect_path) {
  std::ofstream frames(frames_path), expect(expect_path);
  if (!frames || !expect) {
    std::cerr << "ema-canframe: cannot write " << frames_path << " or " << expect_path << "\n";
    return 1;
  }
  double t = 0.0;
  const auto emit = [&](const auto& m) {
    frames << format_candump(encode(m), t, "vcan0") << "\n";
    expect << describe(m) << "\n";
    t += 0.001;
  };
  for (int g = 1; g <= kSetpointGroups; ++g) {
    SetpointGroup m;
    m.group = g;
    m.current_counts = {static_cast<std::int16_t>(kSetpointMaxCounts - g), static_cast<std::int16_t>(-g),
                        kSetpointMinCounts, static_cast<std::int16_t>(123 * g)};
    m.counter = static_cast<std::uint8_t>(g + 9);
    emit(m);
  }
  SetpointFd fd;
  for (int k = 0; k < kMaxCoils; ++k) fd.current_counts[static_cast<std::size_t>(k)] = static_cast<std::int16_t>(257 * k - 2047);
  fd.counter = 14;
  emit(fd);
  emit(Sync{0});
  emit(Sync{14});
  emit(Nmt{NmtCommand::kStart, kNmtAllNodes});
  emit(Nmt{NmtCommand::kResetNode, 7});
  emit(Heartbeat{1, NodeState::kOperational, error_flag::kOverCurrent | error_flag::kDeEnergized, 0});
  emit(Heartbeat{16, NodeState::kPreOperational, 0xFFFF, 14});
  emit(Heartbeat{kControllerId, NodeState::kOperational, 0, 5});
  emit(Status{1, 0, 1234, 45, 0, 192, 3});
  emit(Status{9, 15, -32768, -128, 0x8001, 255, 14});
  emit(Status{16, 7, 32767, 127, error_flag::kWatchdogExpired, 0, 0});
  emit(Emcy{2, emcy_code::kOverCurrent, error_register::kGeneric | error_register::kCurrent, 0, 2100, 1});
  emit(Emcy{16, emcy_code::kWatchdogExpired, error_register::kCommunication, kEmcyWholeNode, 0xFFFF, 14});
  emit(Emcy{5, emcy_code::kNoError, 0, kEmcyWholeNode, 0, 7});
  return 0;
}

int decode_file(const char* frames_path) {
  std::ifstream in(frames_path);
  if (!in) {
    std::cerr << "ema-canframe: cannot read " << frames_path << "\n";
    return 1;
  }
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto f = parse_candump(line);
    std::cout << (f ? decode_line(*f) : "LINE error=not_a_standard_candump_frame") << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.size() == 3 && args[0] == "encode") return encode_set(argv[2], argv[3]);
  if (args.size() == 2 && args[0] == "decode") return decode_file(argv[2]);
  std::cerr << "usage: ema-canframe encode FRAMES.log EXPECT.txt | ema-canframe decode FRAMES.log\n";
  return 2;
}
