// The decoding boundary of the OpenIGTLink position source: one message (the 58-byte header and its body)
// checked and unpacked through Debian's OpenIGTLink library (protocol 2, header version 1) into a tool
// pose in the tracker's frame and units. No sockets: the receiver thread, the tests and the fuzzer call it.
//
// Checks, in order (docs/openigtlink.md): header version, message type (the configured one of TRANSFORM,
// POSITION, TDATA), device name (when configured), body size against the type's layout, the body's CRC-64
// (the library checks it when asked: Unpack(1)), the TDATA element by name, finiteness, rigidity.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace ema::drivers::igtl {

inline constexpr std::size_t kHeaderBytes = 58;
/// [bytes] Largest body read at all; a header declaring more ends the connection (the stream's framing
/// can no longer be trusted, and reading it would be the flood).
inline constexpr std::uint64_t kMaxBodyBytes = 1U << 20;
/// Largest TDATA element count accepted (70 bytes each).
inline constexpr int kMaxTdataElements = 64;

enum class MessageKind : std::uint8_t { kTransform, kPosition, kTrackingData };
const char* type_name(MessageKind k);  ///< "TRANSFORM", "POSITION", "TDATA"

/// Why a message was rejected.
enum class IgtlError : std::uint8_t {
  kNone,
  kWrongVersion,   ///< header version other than 1
  kWrongType,      ///< not the configured message type
  kWrongDevice,    ///< device name other than the configured one
  kWrongBodySize,  ///< body size in the header not the type's layout, or the bytes given disagree with it
  kTooLarge,       ///< body size beyond kMaxBodyBytes: the connection is closed
  kWrongCrc,       ///< the body's CRC-64 does not match the header's
  kNoElement,      ///< TDATA without an element of the configured name
  kNonFinite,      ///< NaN or infinite value in the pose (handed to the loop as NaN, like the datagram)
  kNonRigid,       ///< rotation not orthonormal with determinant +1 (within kRigidTolerance)
};
const char* to_string(IgtlError e);

/// Largest |R^T R - I| entry and |det R - 1| accepted: the float32 rotation of a rigid pose is within 1e-6.
inline constexpr double kRigidTolerance = 1e-3;

struct DecoderOptions {
  MessageKind kind = MessageKind::kTransform;
  std::string device;   ///< required device name; empty accepts any
  std::string element;  ///< TDATA: the tool's element name; empty takes the first element
};

/// The header's fields the receiver needs before it reads the body.
struct HeaderCheck {
  IgtlError error = IgtlError::kNone;
  std::uint64_t body_bytes = 0;  ///< from the header (valid whenever the header has 58 bytes)
};

/// A decoded tool pose, in the tracker's frame and units.
struct IgtlPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< [tracker units] tool position
  std::uint64_t timestamp = 0;                          ///< the header's 32.32 fixed-point seconds; 0 = none
  std::int64_t timestamp_ns = 0;                        ///< [ns] the same, in nanoseconds of its epoch
};

struct DecodedMessage {
  IgtlError error = IgtlError::kNone;
  IgtlPose pose{};
  bool ok() const { return error == IgtlError::kNone; }
};

/// Reusable decoder (its library message objects are allocated once, in the constructor).
/// Not thread-safe: one per receiver thread.
class IgtlDecoder {
 public:
  explicit IgtlDecoder(const DecoderOptions& options);
  ~IgtlDecoder();
  IgtlDecoder(const IgtlDecoder&) = delete;
  IgtlDecoder& operator=(const IgtlDecoder&) = delete;

  /// Checks a 58-byte header: version, type, device, body size. On kWrongType, kWrongDevice,
  /// kWrongBodySize and kWrongVersion the caller skips body_bytes; on kTooLarge it closes the connection.
  HeaderCheck check_header(std::span<const std::uint8_t, kHeaderBytes> header);

  /// Decodes the body of the message whose header check_header() last accepted.
  DecodedMessage decode_body(std::span<const std::uint8_t> body);

  /// Header and body in one buffer (the fuzzer's and the tests' entry): check_header() then decode_body(),
  /// kWrongBodySize when the buffer's length disagrees with the header.
  DecodedMessage decode(std::span<const std::uint8_t> message);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// [ns] A 32.32 fixed-point OpenIGTLink timestamp in nanoseconds.
std::int64_t timestamp_to_ns(std::uint64_t fixed_point);

}  // namespace ema::drivers::igtl
