// The coil-driver CAN protocol: identifiers, frame layouts, scales and the pure encoders/decoders of
// both directions (controller -> drivers and driver -> controller). docs/can-protocol.md is the prose
// reference; drivers/can/ema_coils.dbc describes the same frames for standard tools.
//
// All multi-byte fields are little-endian ("Intel" in DBC terms). Every function here is pure, allocates
// nothing and may be called from the real-time thread.
#pragma once

#include "drivers/can/e2e.hpp"
#include "drivers/can/frame.hpp"

#include <array>
#include <cstdint>

namespace ema::drivers::can {

// ---- identifiers (CANopen-style, node-ID based, 11-bit) --------------------------------------------
inline constexpr std::uint32_t kIdNmt = 0x000;            ///< controller -> nodes: network management
inline constexpr std::uint32_t kIdSync = 0x080;           ///< controller -> nodes: apply setpoints now
inline constexpr std::uint32_t kIdEmcyBase = 0x080;       ///< node -> controller: 0x080 + node
inline constexpr std::uint32_t kIdSetpointFd = 0x200;     ///< controller -> nodes: all setpoints (FD)
inline constexpr std::uint32_t kIdSetpointBase = 0x200;   ///< controller -> nodes: 0x200 + group (1..4)
inline constexpr std::uint32_t kIdStatusBase = 0x280;     ///< node -> controller: 0x280 + node
inline constexpr std::uint32_t kIdHeartbeatBase = 0x700;  ///< both ways: 0x700 + node

inline constexpr std::uint8_t kMinNodeId = 1;
inline constexpr std::uint8_t kMaxNodeId = 127;
inline constexpr std::uint8_t kNmtAllNodes = 0;

// ---- setpoints -------------------------------------------------------------------------------------
inline constexpr int kMaxCoils = 16;
inline constexpr int kCoilsPerGroup = 4;                      ///< classic frame: 4 x 12-bit currents
inline constexpr int kSetpointGroups = kMaxCoils / kCoilsPerGroup;
inline constexpr int kSetpointBits = 12;                      ///< signed two's complement per current
inline constexpr std::int16_t kSetpointMaxCounts = 2047;      ///< symmetric range, -2048 is never sent
inline constexpr std::int16_t kSetpointMinCounts = -2047;
inline constexpr double kDefaultCurrentScaleAPerCount = 0.01;  ///< [A/count] default: +-20.47 A

// ---- frame lengths [bytes] -------------------------------------------------------------------------
inline constexpr std::uint8_t kLenNmt = 2;
inline constexpr std::uint8_t kLenSync = 1;
inline constexpr std::uint8_t kLenSetpointGroup = 8;
inline constexpr std::uint8_t kLenSetpointFd = 32;
inline constexpr std::uint8_t kLenHeartbeat = 5;
inline constexpr std::uint8_t kLenStatus = 8;
inline constexpr std::uint8_t kLenEmcy = 8;

inline constexpr double kSupplyVoltsPerCount = 0.25;  ///< [V/count] status supply voltage

/// NMT command specifiers (CiA 301).
enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kEnterPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};

/// Node states reported in heartbeats (CiA 301 values).
enum class NodeState : std::uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
};

/// Error flags of heartbeat and status frames (bit positions are the protocol's).
namespace error_flag {
inline constexpr std::uint16_t kOverCurrent = 1U << 0;
inline constexpr std::uint16_t kOverTemperature = 1U << 1;
inline constexpr std::uint16_t kSupplyUnderVoltage = 1U << 2;
inline constexpr std::uint16_t kSupplyOverVoltage = 1U << 3;
inline constexpr std::uint16_t kE2eFailure = 1U << 4;          ///< setpoints failing their E2E check
inline constexpr std::uint16_t kWatchdogExpired = 1U << 5;     ///< latched until NMT reset
inline constexpr std::uint16_t kControllerHeartbeatLost = 1U << 6;
inline constexpr std::uint16_t kInternal = 1U << 7;
inline constexpr std::uint16_t kDeEnergized = 1U << 8;         ///< outputs held at zero current
}  // namespace error_flag

/// Emergency error codes (CiA 301 / CiA 402 where one fits, 0xFFxx device-specific otherwise).
namespace emcy_code {
inline constexpr std::uint16_t kNoError = 0x0000;           ///< error reset: clears the emergency
inline constexpr std::uint16_t kOverCurrent = 0x2310;
inline constexpr std::uint16_t kSupplyOverVoltage = 0x3210;
inline constexpr std::uint16_t kSupplyUnderVoltage = 0x3220;
inline constexpr std::uint16_t kOverTemperature = 0x4210;
inline constexpr std::uint16_t kControllerHeartbeatLost = 0x8130;
inline constexpr std::uint16_t kE2eFailure = 0xFF01;
inline constexpr std::uint16_t kWatchdogExpired = 0xFF02;
}  // namespace emcy_code

/// CiA 301 error register bits carried in emergencies.
namespace error_register {
inline constexpr std::uint8_t kGeneric = 1U << 0;
inline constexpr std::uint8_t kCurrent = 1U << 1;
inline constexpr std::uint8_t kVoltage = 1U << 2;
inline constexpr std::uint8_t kTemperature = 1U << 3;
inline constexpr std::uint8_t kCommunication = 1U << 4;
}  // namespace error_register

inline constexpr std::uint8_t kEmcyWholeNode = 0xFF;  ///< EMCY channel value for node-wide faults

// ---- messages --------------------------------------------------------------------------------------

/// Classic setpoint frame: currents of coils 4(group-1) .. 4(group-1)+3.
struct SetpointGroup {
  int group = 1;                                           ///< 1..4
  std::array<std::int16_t, kCoilsPerGroup> current_counts{};  ///< [current scale] per slot
  std::uint8_t counter = 0;                                ///< E2E alive counter 0..14
};

/// CAN FD setpoint frame: currents of all 16 coil slots.
struct SetpointFd {
  std::array<std::int16_t, kMaxCoils> current_counts{};  ///< [current scale] per coil
  std::uint8_t counter = 0;
};

/// SYNC: apply the setpoints whose counter equals this one.
struct Sync {
  std::uint8_t counter = 0;  ///< the alive counter of this cycle's setpoint frames
};

struct Nmt {
  NmtCommand command = NmtCommand::kStart;
  std::uint8_t node_id = kNmtAllNodes;  ///< 0 addresses every node
};

/// Heartbeat of a driver node or of the controller.
struct Heartbeat {
  std::uint8_t node_id = 0;
  NodeState state = NodeState::kBootUp;
  std::uint16_t error_flags = 0;  ///< error_flag bits
  std::uint8_t counter = 0;
};

/// Status of one channel (coil) of a driver node.
struct Status {
  std::uint8_t node_id = 0;
  std::uint8_t channel = 0;              ///< 0..15
  std::int16_t current_counts = 0;       ///< [current scale] measured coil current
  std::int8_t temperature_c = 0;         ///< [degC] output stage temperature
  std::uint16_t error_flags = 0;         ///< error_flag bits
  std::uint8_t supply_counts = 0;        ///< [0.25 V] supply voltage
  std::uint8_t counter = 0;
};

/// Emergency of a driver node (CiA 301 layout in bytes 0..2).
struct Emcy {
  std::uint8_t node_id = 0;
  std::uint16_t error_code = 0;      ///< emcy_code
  std::uint8_t error_register = 0;   ///< error_register bits
  std::uint8_t channel = kEmcyWholeNode;
  std::uint16_t detail = 0;          ///< fault-specific value (e.g. measured counts, degC)
  std::uint8_t counter = 0;
};

// ---- identifiers of node messages -------------------------------------------------------------------
constexpr std::uint32_t setpoint_group_id(int group) {
  return kIdSetpointBase + static_cast<std::uint32_t>(group);
}
constexpr std::uint32_t emcy_id(std::uint8_t node) { return kIdEmcyBase + node; }
constexpr std::uint32_t status_id(std::uint8_t node) { return kIdStatusBase + node; }
constexpr std::uint32_t heartbeat_id(std::uint8_t node) { return kIdHeartbeatBase + node; }

// ---- encoders: always produce a well-formed frame (E2E filled in) -----------------------------------
Frame encode(const SetpointGroup& m);
Frame encode(const SetpointFd& m);
Frame encode(const Sync& m);
Frame encode(const Nmt& m);
Frame encode(const Heartbeat& m);
Frame encode(const Status& m);
Frame encode(const Emcy& m);

// ---- decoders --------------------------------------------------------------------------------------

/// Why a frame was not decoded. kWrongCrc frames still carry their identifier-derived fields.
enum class DecodeError : std::uint8_t {
  kNone,
  kWrongId,      ///< identifier is not this message's
  kWrongLength,  ///< payload length is not this message's
  kWrongFormat,  ///< classic frame where FD is required, or the other way round
  kWrongCrc,     ///< E2E CRC does not match
  kBadValue,     ///< a field holds a value the protocol does not define
};

const char* to_string(DecodeError e);

template <class T>
struct Decoded {
  DecodeError error = DecodeError::kNone;
  T message{};
  bool ok() const { return error == DecodeError::kNone; }
};

Decoded<SetpointGroup> decode_setpoint_group(const Frame& f);
Decoded<SetpointFd> decode_setpoint_fd(const Frame& f);
Decoded<Sync> decode_sync(const Frame& f);
Decoded<Nmt> decode_nmt(const Frame& f);
Decoded<Heartbeat> decode_heartbeat(const Frame& f);
Decoded<Status> decode_status(const Frame& f);
Decoded<Emcy> decode_emcy(const Frame& f);

/// What an identifier means in this protocol.
enum class MessageKind : std::uint8_t {
  kUnknown, kNmt, kSync, kEmcy, kSetpointFd, kSetpointGroup, kStatus, kHeartbeat,
};

struct Classified {
  MessageKind kind = MessageKind::kUnknown;
  std::uint8_t node_id = 0;  ///< node of node-based messages, group of kSetpointGroup
};

/// Maps an identifier to its message kind (does not look at the payload).
Classified classify(std::uint32_t id);

// ---- current scaling -------------------------------------------------------------------------------

/// Counts for a current [A]: rounded to nearest, saturated to +-kSetpointMaxCounts (a limit that only
/// reduces); *clamped is set when saturation happened. current_a must be finite.
std::int16_t current_to_counts(double current_a, double scale_a_per_count, bool* clamped = nullptr);

constexpr double counts_to_current(std::int16_t counts, double scale_a_per_count) {
  return static_cast<double>(counts) * scale_a_per_count;
}

}  // namespace ema::drivers::can
