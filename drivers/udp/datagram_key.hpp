// The key of the authenticated position datagram (version 2, docs/position-datagram.md): HMAC-SHA-512-256
// (libsodium's crypto_auth) over the first 56 bytes of a datagram, a 32-byte tag. The key is kept only as
// the HMAC state it keys (the inner and outer hash after the padded key), locked into RAM with
// sodium_mlock and wiped with sodium_memzero when the object goes; tagging and verifying copy that state
// and hash the 56 bytes, so each costs two SHA-512 blocks and allocates nothing.
#pragma once

#include <sodium.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace ema::drivers::udp {

inline constexpr std::size_t kKeyLen = crypto_auth_hmacsha512256_KEYBYTES;  ///< [bytes] 32
inline constexpr std::size_t kTagLen = crypto_auth_hmacsha512256_BYTES;     ///< [bytes] 32

class DatagramKey final {
 public:
  struct CreateResult {
    std::unique_ptr<DatagramKey> key;
    std::string error;  ///< why sodium_init or sodium_mlock failed
  };
  /// Keys the HMAC with bytes (which the caller wipes). Start-up only (allocates).
  static CreateResult from_bytes(std::span<const std::uint8_t, kKeyLen> bytes);

  ~DatagramKey();
  DatagramKey(const DatagramKey&) = delete;
  DatagramKey& operator=(const DatagramKey&) = delete;

  /// The tag of message. Does not block or allocate (the loop's thread may call it).
  void tag(std::span<const std::uint8_t> message, std::span<std::uint8_t, kTagLen> out) const;
  /// True when tag is message's, compared in constant time (crypto_verify_32). Called from the loop's
  /// thread for every authenticated datagram; does not block or allocate.
  bool verify(std::span<const std::uint8_t> message, std::span<const std::uint8_t, kTagLen> tag) const;

 private:
  DatagramKey() = default;
  crypto_auth_hmacsha512256_state keyed_{};
  bool locked_ = false;
};

}  // namespace ema::drivers::udp
