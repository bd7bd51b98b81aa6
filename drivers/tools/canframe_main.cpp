// ema-canframe: the project's codec on the command line, for the cross-check against the DBC file with
// independent readers (drivers/tests/dbc_crosscheck.py).
//
//   ema-canframe encode FRAMES.log EXPECT.txt  encodes a fixed set of messages; writes the frames as a
//                                              candump log and, per frame, the signal values it meant
//   ema-canframe decode FRAMES.log             decodes every frame of a candump log and prints its
//                                              signals (or the decode error)
// Signal lines read "MESSAGE_NAME Signal=value ..." with DBC names and physical values.
#include "drivers/can/candump.hpp"
#include "drivers/can/protocol.hpp"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace {

using namespace ema::drivers::can;

constexpr double kScale = kDefaultCurrentScaleAPerCount;  // the scale the committed DBC states
constexpr std::uint8_t kControllerId = 0x7F;

class Line {
 public:
  explicit Line(const std::string& name) : text_(name) {}
  Line& add(const char* signal, double value) {
    char buf[96];
    std::snprintf(buf, sizeof buf, " %s=%.10g", signal, value);
    text_ += buf;
    return *this;
  }
  const std::string& str() const { return text_; }

 private:
  std::string text_;
};

std::string describe(const SetpointGroup& m) {
  Line l("SETPOINT_G" + std::to_string(m.group));
  for (int j = 0; j < kCoilsPerGroup; ++j) {
    const std::string sig = "Coil" + std::to_string(4 * (m.group - 1) + j + 1) + "_Current";
    l.add(sig.c_str(), counts_to_current(m.current_counts[static_cast<std::size_t>(j)], kScale));
  }
  return l.add("E2E_Counter", m.counter).add("Reserved", 0).str();
}

std::string describe(const SetpointFd& m) {
  Line l("SETPOINT_FD");
  for (int k = 0; k < kMaxCoils; ++k) {
    const std::string sig = "Coil" + std::to_string(k + 1) + "_Current";
    l.add(sig.c_str(), counts_to_current(m.current_counts[static_cast<std::size_t>(k)], kScale));
  }
  return l.add("E2E_Counter", m.counter).str();
}

std::string describe(const Sync& m) { return Line("SYNC").add("SYNC_Counter", m.counter).str(); }

std::string describe(const Nmt& m) {
  return Line("NMT").add("NMT_Command", static_cast<int>(m.command)).add("NMT_NodeId", m.node_id).str();
}

std::string describe(const Heartbeat& m) {
  const std::string name = m.node_id == kControllerId ? "HEARTBEAT_CONTROLLER" : "HEARTBEAT_N" + std::to_string(m.node_id);
  return Line(name)
      .add("HB_State", static_cast<int>(m.state))
      .add("HB_ErrorFlags", m.error_flags)
      .add("E2E_Counter", m.counter)
      .str();
}

std::string describe(const Status& m) {
  return Line("STATUS_N" + std::to_string(m.node_id))
      .add("Status_Current", counts_to_current(m.current_counts, kScale))
      .add("Status_Temperature", m.temperature_c)
      .add("Status_ErrorFlags", m.error_flags)
      .add("Status_Supply", m.supply_counts * kSupplyVoltsPerCount)
      .add("Status_Channel", m.channel)
      .add("E2E_Counter", m.counter)
      .str();
}

std::string describe(const Emcy& m) {
  return Line("EMCY_N" + std::to_string(m.node_id))
      .add("EMCY_ErrorCode", m.error_code)
      .add("EMCY_ErrorRegister", m.error_register)
      .add("EMCY_Channel", m.channel)
      .add("EMCY_Detail", m.detail)
      .add("E2E_Counter", m.counter)
      .str();
}

// Error texts with '_' for ' ', so that every field stays one whitespace-separated token.
std::string token(std::string text) {
  for (char& c : text) c = c == ' ' ? '_' : c;
  return text;
}

template <class D>
std::string describe_decoded(const D& d, const std::string& name) {
  if (!d.ok()) return name + " error=" + token(to_string(d.error));
  return describe(d.message);
}

std::string decode_line(const Frame& f) {
  const Classified c = classify(f.id);
  char id[16];
  std::snprintf(id, sizeof id, "ID_%03X", static_cast<unsigned>(f.id));
  switch (c.kind) {
    case MessageKind::kNmt: return describe_decoded(decode_nmt(f), id);
    case MessageKind::kSync: return describe_decoded(decode_sync(f), id);
    case MessageKind::kSetpointFd: return describe_decoded(decode_setpoint_fd(f), id);
    case MessageKind::kSetpointGroup: return describe_decoded(decode_setpoint_group(f), id);
    case MessageKind::kStatus: return describe_decoded(decode_status(f), id);
    case MessageKind::kHeartbeat: return describe_decoded(decode_heartbeat(f), id);
    case MessageKind::kEmcy: return describe_decoded(decode_emcy(f), id);
    case MessageKind::kUnknown: break;
  }
  return std::string(id) + " error=unknown_identifier";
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
