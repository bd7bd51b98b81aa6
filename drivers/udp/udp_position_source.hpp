// The controller's end of the position stream: a non-blocking UDP socket that implements
// hal::PositionSource. Rejected datagrams are counted by reason, never fatal to the loop. A well-formed
// datagram carrying a non-finite position or quality is the exception: it is counted as non-finite and
// still handed to the loop, whose finite check turns it into a fault in that cycle (a tracker that lost
// the robot must not look like a merely late one).
#pragma once

#include "drivers/clock_sync/timestamp_mapper.hpp"
#include "drivers/udp/position_datagram.hpp"
#include "hal/position_source.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace ema::drivers::udp {

struct UdpSourceOptions {
  std::string bind_address = "127.0.0.1";  ///< IPv4 address to listen on
  std::uint16_t port = 0;                  ///< UDP port; 0 lets the kernel pick one (tests)
  int axes = 1;                            ///< datagrams must carry exactly this many axes
  /// [ns] subtracted from every datagram timestamp to put it on the loop's clock. On one host both sides
  /// use CLOCK_MONOTONIC and this is the loop's epoch; a real bench puts its estimated offset here.
  std::int64_t tracker_to_loop_offset_ns = 0;
  /// How the stamps relate to this host's clocks ([can] position_clock, docs/clock-sync.md): same =
  /// CLOCK_MONOTONIC (subtract the offset above, the loop's epoch), realtime = CLOCK_REALTIME (also
  /// subtract realtime_minus_monotonic_ns), estimated = another computer's clock, fitted online from
  /// (stamp, arrival) pairs.
  clock_sync::ClockMode clock = clock_sync::ClockMode::kSame;
  std::int64_t realtime_minus_monotonic_ns = 0;  ///< [ns] CLOCK_REALTIME - CLOCK_MONOTONIC at start
  /// The stream's key ([can] position_key_file): given, only version-2 datagrams carrying its tag are
  /// accepted; absent, only version 1 (the configuration then binds loopback only).
  std::shared_ptr<const DatagramKey> key;
  /// IPv4 addresses datagrams are accepted from ([can] position_allow); empty accepts any sender.
  std::vector<std::string> allow;
  /// [ns] a datagram stamped more than this before the newest accepted one is too old ([can]
  /// position_max_age_s): with the sequence rule, what keeps a recorded datagram from being replayed.
  std::int64_t max_age_ns = 1'000'000'000;
  /// [ns] With clock = estimated: the part of the smallest image-to-arrival delay that is known (the
  /// tracker's processing time; [can] position_min_delay_s). The estimate maps a stamp to the image's
  /// instant plus that smallest delay, which one-way stamps cannot tell from the clock offset; this much of
  /// it is taken off every mapped stamp (docs/clock-sync.md).
  std::int64_t min_delay_ns = 0;
  /// Datagrams read per poll() at most: what a flood costs the loop per cycle (the rest waits in the
  /// socket for the next cycle, counted in UdpSourceCounters::capped_polls).
  int max_datagrams_per_poll = 64;
};

/// Most entries of UdpSourceOptions::allow.
inline constexpr std::size_t kMaxAllowedSenders = 16;

/// Counters by reason, beyond hal::PositionSourceStats (whose rejected_malformed is their sum).
struct UdpSourceCounters {
  std::uint64_t datagrams = 0;     ///< every datagram read from the socket
  std::uint64_t wrong_length = 0;
  std::uint64_t wrong_magic = 0;
  std::uint64_t wrong_version = 0;
  std::uint64_t wrong_crc = 0;
  std::uint64_t bad_value = 0;     ///< field out of range or axis count mismatch
  std::uint64_t superseded = 0;    ///< accepted, not handed over: a newer or non-finite one came in that poll
  std::uint64_t socket_errors = 0;
  // Authentication and replay, outside rejected_malformed (hal::PositionSourceStats::rejected_unauthentic
  // is the sum of the first three, rejected_too_old the fourth):
  std::uint64_t bad_mac = 0;          ///< version 2 whose tag is not the key's (forged, another key)
  std::uint64_t unauthenticated = 0;  ///< version 1 while a key is configured
  std::uint64_t not_allowed = 0;      ///< from a sender outside the allow-list, not decoded
  std::uint64_t too_old = 0;          ///< stamped more than max_age before the newest accepted one
  std::uint64_t capped_polls = 0;     ///< polls that stopped at max_datagrams_per_poll, the rest left queued
};

class UdpPositionSource final : public hal::PositionSource {
 public:
  struct CreateResult {
    std::unique_ptr<UdpPositionSource> source;
    std::string error;  ///< names the address, the port and the failing step
  };
  /// Opens and binds the socket (non-blocking). Start-up only (allocates). Refuses an allow-list entry
  /// that is not an IPv4 address, more than kMaxAllowedSenders of them, and a per-poll cap below 1.
  static CreateResult create(const UdpSourceOptions& options);

  ~UdpPositionSource() override;
  UdpPositionSource(const UdpPositionSource&) = delete;
  UdpPositionSource& operator=(const UdpPositionSource&) = delete;

  /// Reads at most max_datagrams_per_poll datagrams and returns the newest accepted measurement. In
  /// order: a sender outside the allow-list is not_allowed; then the decoder's checks (with the key: a
  /// version-1 datagram is unauthenticated, a wrong tag a bad MAC); a stamp more than max_age before the
  /// newest accepted one is too old; a sequence number not newer than the last accepted one is a
  /// duplicate (equal) or reordered (older, modulo 2^32).
  ///
  /// Non-finite datagrams (CRC, version, layout and axis count right, sequence newer, but a position or
  /// the quality NaN or infinite) count in stats().rejected_non_finite, not in received, and are returned:
  /// one such datagram makes this poll's result non-finite whatever finite ones came with it (the newest
  /// non-finite one is returned; finite ones count as superseded). Where only the quality (or an unused
  /// axis slot) is non-finite, the position is returned as NaN, so that the loop's check of the position
  /// catches it. The loop must not
  /// feed such a measurement to the estimator.
  /// Called every cycle from the real-time thread; does not block or allocate.
  std::optional<control::PositionMeasurement> poll() override;

  hal::PositionSourceStats stats() const override { return stats_; }
  const UdpSourceCounters& counters() const { return counters_; }
  bool authenticated() const { return key_ != nullptr; }  ///< a key is configured: version 2 only
  /// How the stamps are put on the loop's clock, and with "estimated" the estimate of the tracker's clock.
  const clock_sync::TimestampMapper& clock() const { return mapper_; }
  /// [ns] The newest accepted datagram's stamp, on the tracker's clock (0 before the first).
  std::int64_t newest_stamp_ns() const { return newest_stamp_ns_; }
  std::uint16_t port() const { return port_; }  ///< the bound port (the kernel's pick when 0 was asked)
  int native_handle() const { return sock_; }
  /// True when a datagram is waiting (does not consume it). Does not block.
  bool readable() const;

 private:
  UdpPositionSource(int sock, std::uint16_t port, const UdpSourceOptions& options);
  void reject(DatagramError e);
  /// True when sequence is newer than the last accepted one (or the first), which it then becomes;
  /// otherwise counts the datagram as a duplicate or reordered.
  bool newer(std::uint32_t sequence);
  /// True when d is to be handed on: well-formed (or merely non-finite), with this source's axis count
  /// and a newer sequence number. Counts the reason of a refusal.
  bool accept(const DecodedDatagram& d);
  /// True when the sender's IPv4 address (network byte order) may send.
  bool allowed(std::uint32_t address) const;

  int sock_;
  std::uint16_t port_;
  int axes_;
  std::int64_t offset_ns_;
  clock_sync::TimestampMapper mapper_;
  std::shared_ptr<const DatagramKey> key_;
  std::array<std::uint32_t, kMaxAllowedSenders> allow_{};  ///< network byte order
  std::size_t allow_count_ = 0;
  std::int64_t max_age_ns_;
  int max_per_poll_;
  std::int64_t min_delay_ns_;
  bool has_last_ = false;
  std::uint32_t last_sequence_ = 0;
  std::int64_t newest_stamp_ns_ = 0;  ///< [ns] tracker clock: the newest accepted datagram's stamp
  hal::PositionSourceStats stats_{};
  UdpSourceCounters counters_{};
};

}  // namespace ema::drivers::udp
