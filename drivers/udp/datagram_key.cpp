#include "drivers/udp/datagram_key.hpp"

namespace ema::drivers::udp {

DatagramKey::CreateResult DatagramKey::from_bytes(std::span<const std::uint8_t, kKeyLen> bytes) {
  // sodium_init returns 1 when another caller initialised the library first: both are success.
  if (sodium_init() < 0) return {nullptr, "position key: sodium_init failed (libsodium could not initialise)"};
  std::unique_ptr<DatagramKey> k(new DatagramKey);
  // Locked before the key goes in, so that the keyed state never reaches swap.
  if (sodium_mlock(&k->keyed_, sizeof k->keyed_) != 0)
    return {nullptr, "position key: sodium_mlock refused to lock its " + std::to_string(sizeof k->keyed_) +
                         " bytes into RAM (RLIMIT_MEMLOCK too low: ulimit -l)"};
  k->locked_ = true;
  crypto_auth_hmacsha512256_init(&k->keyed_, bytes.data(), bytes.size());
  return {std::move(k), {}};
}

DatagramKey::~DatagramKey() {
  sodium_memzero(&keyed_, sizeof keyed_);
  if (locked_) sodium_munlock(&keyed_, sizeof keyed_);
}

void DatagramKey::tag(std::span<const std::uint8_t> message, std::span<std::uint8_t, kTagLen> out) const {
  crypto_auth_hmacsha512256_state s = keyed_;
  crypto_auth_hmacsha512256_update(&s, message.data(), message.size());
  crypto_auth_hmacsha512256_final(&s, out.data());
  sodium_memzero(&s, sizeof s);
}

bool DatagramKey::verify(std::span<const std::uint8_t> message, std::span<const std::uint8_t, kTagLen> t) const {
  std::array<std::uint8_t, kTagLen> expected{};
  tag(message, expected);
  const bool same = crypto_verify_32(expected.data(), t.data()) == 0;
  sodium_memzero(expected.data(), expected.size());
  return same;
}

}  // namespace ema::drivers::udp
