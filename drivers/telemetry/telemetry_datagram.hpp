// The telemetry datagram from the controller to whoever watches it (ema-monitor; docs/telemetry.md):
// little-endian, magic + version, the publisher's session, a sequence number shared by both kinds, the
// loop time, a payload (a decimated sample of the loop or an event) and a CRC-32. The encoder and decoder
// are pure and allocate nothing.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace ema::drivers::telemetry {

inline constexpr std::uint32_t kMagic = 0x54414D45U;  ///< "EMAT" in the first four bytes
inline constexpr std::uint8_t kVersion = 1;
inline constexpr std::size_t kHeaderLen = 24;         ///< [bytes] before the payload
inline constexpr std::size_t kCrcLen = 4;             ///< [bytes] after it
inline constexpr int kMaxAxes = 3;
inline constexpr int kMaxCoils = 16;
inline constexpr std::size_t kSampleFixedLen = 360;   ///< [bytes] sample payload before the coil block
inline constexpr std::size_t kSampleCoilLen = 24;     ///< [bytes] per coil: current, limit, temperature
inline constexpr std::size_t kEventLen = 16;          ///< [bytes] event payload
inline constexpr std::size_t kMaxDatagramLen = kHeaderLen + kSampleFixedLen + kMaxCoils * kSampleCoilLen + kCrcLen;

enum class Kind : std::uint8_t { kSample = 1, kEvent = 2 };

/// Bits of TelemetrySample::flags.
inline constexpr std::uint8_t kFlagSaturated = 1U << 0;         ///< the cap or a current limit reduced u
inline constexpr std::uint8_t kFlagAuthorityOk = 1U << 1;       ///< holding the reference fits in the cap
inline constexpr std::uint8_t kFlagEstimatorStarved = 1U << 2;  ///< no accepted measurement for too long
inline constexpr std::uint8_t kFlagEstimatorDiverged = 1U << 3; ///< covariance or innovations out of bounds
inline constexpr std::uint8_t kFlagsKnown = 0x0F;

/// The highest supervisor state the controller defines (firmware/supervisor.hpp: 0 boot .. 6 shutdown).
inline constexpr std::uint8_t kMaxState = 6;

/// One decimated cycle of the loop. Figures a HAL cannot give (a temperature in simulation, loop timing
/// in virtual time, a tracker rate before its first second) are NaN.
struct TelemetrySample {
  std::uint8_t axes = 1;            ///< 1..3 axes carried (the rest of each vector is zero)
  std::uint8_t coils = 1;           ///< 1..16 coils carried
  std::uint8_t state = 0;           ///< supervisor state, 0..kMaxState
  std::uint8_t limited_by = 0;      ///< bit 0 the gradient cap, bit 1 a coil's current limit
  std::uint8_t flags = 0;           ///< kFlag* bits
  std::uint8_t arm_blockers = 0;    ///< what arming lacked: bit 0 drivers, 1 position, 2 estimator, 3 deadman
  std::uint32_t fault_flags = 0;    ///< latched fault bits (firmware/supervisor.hpp)
  std::array<double, kMaxAxes> y_m{};        ///< [m] position the law used (the estimate)
  std::array<double, kMaxAxes> yd_m{};       ///< [m] reference
  std::array<double, kMaxAxes> e_m{};        ///< [m] yd - y
  std::array<double, kMaxAxes> u_tpm{};      ///< [T/m] applied gradient
  std::array<double, kMaxAxes> uraw_tpm{};   ///< [T/m] requested gradient, before the cap
  std::array<double, kMaxAxes> vhat_mps{};   ///< [m/s] velocity estimate
  std::array<double, kMaxAxes> vfhat_mps{};  ///< [m/s] flow estimate
  std::array<double, kMaxAxes> workspace_min_m{};  ///< [m] the supervisor's workspace box
  std::array<double, kMaxAxes> workspace_max_m{};  ///< [m]
  double gradient_cap_tpm = 0.0;      ///< [T/m] magnitude cap of u
  double tracker_rate_hz = 0.0;       ///< [Hz] measurements received over the last second (NaN: none yet)
  double tracker_latency_s = 0.0;     ///< [s] age of the newest measurement when it arrived (NaN: none yet)
  double estimator_age_s = 0.0;       ///< [s] age of the estimator's newest accepted measurement
  double estimator_sigma_m = 0.0;     ///< [m] largest position 1-sigma of any axis
  double estimator_nis = 0.0;         ///< normalised innovation squared of the last accepted measurement
  double wake_p50_us = 0.0;           ///< [us] loop wake-up latency since start (NaN: not paced)
  double wake_p99_us = 0.0;           ///< [us]
  double wake_max_us = 0.0;           ///< [us]
  double compute_p50_us = 0.0;        ///< [us] loop compute time since start (NaN: not paced)
  double compute_p99_us = 0.0;        ///< [us]
  double compute_max_us = 0.0;        ///< [us]
  std::uint64_t loop_cycles = 0;      ///< cycles run since start
  std::uint64_t loop_overruns = 0;    ///< cycles whose compute exceeded the period
  std::uint64_t ring_dropped = 0;     ///< records the loop dropped at a full telemetry ring
  std::uint64_t send_failed = 0;      ///< datagrams the publisher could not send (socket buffer full)
  std::array<double, kMaxCoils> current_a{};        ///< [A] setpoint of each coil
  std::array<double, kMaxCoils> current_limit_a{};  ///< [A] its limit
  std::array<double, kMaxCoils> temperature_c{};    ///< [degC] its driver's output stage (NaN: no reading)
};

enum class EventType : std::uint8_t {
  kStateChange = 1,  ///< the supervisor changed state (the first datagram of a session is one, from 255)
  kFault = 2,        ///< fault bits latched (new_faults)
  kReset = 3,        ///< the latched faults were cleared (the operator's reset)
};

/// Something that happened in one cycle; every one is sent, none is decimated.
struct TelemetryEvent {
  EventType type = EventType::kStateChange;
  std::uint8_t from_state = 0;    ///< state before the cycle (255: the session's first cycle)
  std::uint8_t to_state = 0;      ///< state after it
  std::uint32_t fault_flags = 0;  ///< latched faults after the cycle
  std::uint32_t new_faults = 0;   ///< bits that latched in this cycle
};

/// The header fields every datagram carries.
struct Header {
  Kind kind = Kind::kSample;
  std::uint32_t session = 0;   ///< chosen at the publisher's start: a new value means the controller restarted
  std::uint32_t sequence = 0;  ///< +1 per datagram of a session, both kinds; gaps are losses
  std::int64_t t_ns = 0;       ///< [ns] loop time of the cycle
};

enum class DecodeError : std::uint8_t {
  kNone,
  kWrongLength,    ///< shorter than a header and CRC, or not header + payload_len + CRC
  kWrongMagic,     ///< not a telemetry datagram
  kWrongVersion,   ///< a version this decoder does not know
  kWrongCrc,       ///< corrupted on the way
  kWrongKind,      ///< neither a sample nor an event
  kWrongPayload,   ///< payload length not that of its kind (and, for a sample, its coil count)
  kBadValue,       ///< a field outside its range: axes, coils, state, flags, event type, reserved bytes
};
inline constexpr int kDecodeErrorCount = 8;

const char* to_string(DecodeError e);

struct Decoded {
  DecodeError error = DecodeError::kNone;
  Header header{};
  TelemetrySample sample{};  ///< when header.kind is kSample and error is kNone
  TelemetryEvent event{};    ///< when header.kind is kEvent and error is kNone
  bool ok() const { return error == DecodeError::kNone; }
};

/// Writes a sample datagram into out; returns its length. Axes above s.axes and coils above s.coils are
/// not sent. s.axes must be 1..3 and s.coils 1..16.
std::size_t encode_sample(const Header& h, const TelemetrySample& s, std::span<std::uint8_t, kMaxDatagramLen> out);
/// Writes an event datagram into out; returns its length.
std::size_t encode_event(const Header& h, const TelemetryEvent& e, std::span<std::uint8_t, kMaxDatagramLen> out);

/// Decodes bytes; checks, in order: length, magic, version, CRC, kind, payload length, field values.
/// Fields the error leaves undecoded are unspecified.
Decoded decode(std::span<const std::uint8_t> bytes);

/// Rewrites the CRC of a datagram of at least kHeaderLen + kCrcLen bytes over its first size - 4 bytes
/// (for tests and the fuzzer, which mutate the fields behind the integrity check).
void fix_crc(std::span<std::uint8_t> bytes);

}  // namespace ema::drivers::telemetry
