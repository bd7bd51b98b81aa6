#include "drivers/can/frame_signals.hpp"

#include "drivers/can/protocol.hpp"

#include <cstdio>

namespace ema::drivers::can {
namespace {

constexpr double kScale = kDefaultCurrentScaleAPerCount;  // the scale the committed DBC states
constexpr std::uint8_t kControllerId = 0x7F;


}  // namespace

void describe(const SetpointGroup& m, FrameSignals& out) {
  out.message = "SETPOINT_G" + std::to_string(m.group);
  for (int j = 0; j < kCoilsPerGroup; ++j)
    out.signals.emplace_back("Coil" + std::to_string(4 * (m.group - 1) + j + 1) + "_Current",
                             counts_to_current(m.current_counts[static_cast<std::size_t>(j)], kScale));
  out.signals.emplace_back("E2E_Counter", m.counter);
  out.signals.emplace_back("Reserved", 0);
}

void describe(const SetpointFd& m, FrameSignals& out) {
  out.message = "SETPOINT_FD";
  for (int k = 0; k < kMaxCoils; ++k)
    out.signals.emplace_back("Coil" + std::to_string(k + 1) + "_Current",
                             counts_to_current(m.current_counts[static_cast<std::size_t>(k)], kScale));
  out.signals.emplace_back("E2E_Counter", m.counter);
}

void describe(const Sync& m, FrameSignals& out) {
  out.message = "SYNC";
  out.signals = {{"SYNC_Counter", m.counter}};
}

void describe(const Nmt& m, FrameSignals& out) {
  out.message = "NMT";
  out.signals = {{"NMT_Command", static_cast<int>(m.command)}, {"NMT_NodeId", m.node_id}};
}

void describe(const Heartbeat& m, FrameSignals& out) {
  out.message = m.node_id == kControllerId ? "HEARTBEAT_CONTROLLER" : "HEARTBEAT_N" + std::to_string(m.node_id);
  out.signals = {{"HB_State", static_cast<int>(m.state)}, {"HB_ErrorFlags", m.error_flags}, {"E2E_Counter", m.counter}};
}

void describe(const Status& m, FrameSignals& out) {
  out.message = "STATUS_N" + std::to_string(m.node_id);
  out.signals = {{"Status_Current", counts_to_current(m.current_counts, kScale)},
                 {"Status_Temperature", m.temperature_c},
                 {"Status_ErrorFlags", m.error_flags},
                 {"Status_Supply", m.supply_counts * kSupplyVoltsPerCount},
                 {"Status_Channel", m.channel},
                 {"E2E_Counter", m.counter}};
}

void describe(const Emcy& m, FrameSignals& out) {
  out.message = "EMCY_N" + std::to_string(m.node_id);
  out.signals = {{"EMCY_ErrorCode", m.error_code}, {"EMCY_ErrorRegister", m.error_register},
                 {"EMCY_Channel", m.channel},      {"EMCY_Detail", m.detail},
                 {"E2E_Counter", m.counter}};
}

namespace {

template <class D>
FrameSignals describe_decoded(const D& d, const std::string& id_name) {
  FrameSignals out;
  if (!d.ok()) {
    out.message = id_name;
    out.error = to_string(d.error);
    return out;
  }
  describe(d.message, out);
  return out;
}

}  // namespace

FrameSignals frame_signals(const Frame& f) {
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
  return FrameSignals{id, "unknown identifier", {}};
}

std::vector<std::string> all_signal_names() {
  std::vector<std::string> n;
  for (int k = 1; k <= kMaxCoils; ++k) n.push_back("Coil" + std::to_string(k) + "_Current");
  for (const char* s : {"E2E_Counter", "Reserved", "SYNC_Counter", "NMT_Command", "NMT_NodeId", "HB_State",
                        "HB_ErrorFlags", "Status_Current", "Status_Temperature", "Status_ErrorFlags", "Status_Supply",
                        "Status_Channel", "EMCY_ErrorCode", "EMCY_ErrorRegister", "EMCY_Channel", "EMCY_Detail"})
    n.emplace_back(s);
  return n;
}

}  // namespace ema::drivers::can
