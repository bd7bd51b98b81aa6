// hal::PositionSource over OpenIGTLink (docs/openigtlink.md): TRANSFORM, POSITION or TDATA from a tracker
// (PLUS, 3D Slicer, a navigation system), in the server or the client role, decoded by Debian's
// OpenIGTLink library on a receiver thread, which converts each pose to the coil frame in metres, puts
// its header timestamp on the loop's clock (same, realtime or estimated) and hands the measurement to the
// loop through a lock-free single-producer single-consumer ring. poll() on the loop's thread only pops.
//
// Rejected messages (wrong type, device or element, a body size the header or the type disagrees with,
// a CRC mismatch, a non-rigid pose, more than max_message_rate_hz) are counted and never handed over. A
// well-formed message with a non-finite pose is counted and handed over as a NaN position, as the
// datagram source does, so the loop faults in that cycle; the loop never feeds it to the estimator. A
// lost link hands nothing: the supervisor's stale-position timeout makes it a fault, as with UDP.
#pragma once

#include "drivers/clock_sync/timestamp_mapper.hpp"
#include "drivers/igtl/frame_transform.hpp"
#include "drivers/igtl/igtl_decoder.hpp"
#include "drivers/igtl/igtl_link.hpp"
#include "firmware/rt/spsc_ring.hpp"
#include "hal/position_source.hpp"

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

namespace ema::drivers::igtl {

struct IgtlSourceOptions {
  LinkOptions link;
  DecoderOptions decoder;
  FrameTransform frame;                  ///< tracker frame and units to the coil frame in metres
  int axes = 1;                          ///< the loop's axes: the first `axes` coil-frame coordinates
  clock_sync::ClockMode clock = clock_sync::ClockMode::kEstimated;
  clock_sync::ClockSyncOptions sync;
  std::int64_t loop_epoch_ns = 0;        ///< [ns] CLOCK_MONOTONIC at the loop's time 0
  std::int64_t realtime_minus_monotonic_ns = 0;  ///< [ns] for clock = realtime, read at start
  double max_message_rate_hz = 500.0;    ///< [Hz] messages beyond this rate (burst: 0.1 s of it) are a flood
};

/// Counters by reason (any thread may read them; the receiver thread writes them).
struct IgtlSourceCounters {
  std::atomic<std::uint64_t> messages{0};        ///< every header read
  std::atomic<std::uint64_t> wrong_version{0};
  std::atomic<std::uint64_t> wrong_type{0};
  std::atomic<std::uint64_t> wrong_device{0};
  std::atomic<std::uint64_t> wrong_body_size{0};  ///< including too large (the connection closed)
  std::atomic<std::uint64_t> wrong_crc{0};
  std::atomic<std::uint64_t> no_element{0};
  std::atomic<std::uint64_t> non_rigid{0};
  std::atomic<std::uint64_t> non_finite{0};
  std::atomic<std::uint64_t> flood{0};           ///< beyond max_message_rate_hz: dropped unread
  std::atomic<std::uint64_t> untimed{0};         ///< accepted with timestamp 0: arrival time used
  std::atomic<std::uint64_t> clock_steps{0};     ///< the tracker's clock stepped (estimated clock)
  std::atomic<std::uint64_t> ring_full{0};       ///< the loop did not poll in time: dropped
  std::atomic<std::uint64_t> accepted{0};        ///< finite poses pushed to the loop
};

class IgtlPositionSource final : public hal::PositionSource {
 public:
  struct CreateResult {
    std::unique_ptr<IgtlPositionSource> source;
    std::string error;
  };
  /// Validates, binds (server) and starts the receiver thread. Start-up only (allocates).
  static CreateResult create(const IgtlSourceOptions& options);
  ~IgtlPositionSource() override;  ///< stops and joins the receiver thread
  IgtlPositionSource(const IgtlPositionSource&) = delete;
  IgtlPositionSource& operator=(const IgtlPositionSource&) = delete;

  /// The newest measurement the receiver thread handed over since the last call (a non-finite one wins
  /// over finite ones of the same interval, as in the datagram source).
  /// Called every cycle from the real-time thread; does not block or allocate.
  std::optional<control::PositionMeasurement> poll() override;
  hal::PositionSourceStats stats() const override { return stats_; }

  const IgtlSourceCounters& counters() const { return counters_; }
  const LinkCounters& link_counters() const { return link_->counters(); }
  std::uint16_t port() const { return link_->port(); }
  const IgtlSourceOptions& options() const { return options_; }

 private:
  explicit IgtlPositionSource(const IgtlSourceOptions& options);
  void on_message(const HeaderCheck& h, std::span<const std::uint8_t> body, std::int64_t arrival_ns);
  bool admit(std::int64_t now_ns);  ///< the flood limit's token bucket

  /// A measurement and whether it is the non-finite kind.
  struct Slot {
    control::PositionMeasurement m{};
    bool non_finite = false;
  };

  IgtlSourceOptions options_;
  IgtlDecoder decoder_;
  std::unique_ptr<IgtlLink> link_;
  clock_sync::TimestampMapper mapper_;
  std::unique_ptr<firmware::rt::SpscRing<Slot, 64>> ring_ = std::make_unique<firmware::rt::SpscRing<Slot, 64>>();
  IgtlSourceCounters counters_;
  hal::PositionSourceStats stats_{};
  std::uint32_t sequence_ = 0;
  double tokens_ = 0.0;
  std::int64_t tokens_at_ns_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace ema::drivers::igtl
