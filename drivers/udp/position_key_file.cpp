#include "drivers/udp/position_key_file.hpp"

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace ema::drivers::udp {
namespace {

std::string octal(unsigned mode) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04o", mode);
  return buf;
}

// What is wrong with the opened file, or "" when it may hold a key.
std::string refusal(const struct stat& st) {
  if (!S_ISREG(st.st_mode)) return "not a regular file";
  const unsigned mode = st.st_mode & 07777U;
  if (mode != 0600U && mode != 0400U)
    return "mode " + octal(mode) + (mode & 077U ? ": open to group or others" : "") +
           "; allowed 0600 or 0400 (chmod 600 FILE)";
  if (st.st_uid != ::geteuid() && st.st_uid != 0)
    return "owned by uid " + std::to_string(st.st_uid) + ", neither the running user (uid " +
           std::to_string(::geteuid()) + ") nor root";
  if (st.st_size != static_cast<off_t>(kKeyLen))
    return std::to_string(static_cast<long long>(st.st_size)) + " bytes; a key file holds exactly " +
           std::to_string(kKeyLen) + " bytes (head -c 32 /dev/urandom > FILE)";
  return {};
}

}  // namespace

DatagramKey::CreateResult load_key_file(const std::string& path) {
  const std::string where = "position key file " + path + ": ";
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) {
    const int e = errno;
    return {nullptr, where + (e == ENOENT ? std::string("not found") : std::strerror(e))};
  }
  struct stat st {};
  std::string why = ::fstat(fd, &st) != 0 ? std::strerror(errno) : refusal(st);
  std::array<std::uint8_t, kKeyLen> bytes{};
  if (why.empty()) {
    const ssize_t n = ::read(fd, bytes.data(), bytes.size());
    if (n != static_cast<ssize_t>(bytes.size())) why = n < 0 ? std::strerror(errno) : "short read";
  }
  ::close(fd);
  if (!why.empty()) return {nullptr, where + why};
  auto r = DatagramKey::from_bytes(bytes);
  sodium_memzero(bytes.data(), bytes.size());
  if (!r.key) r.error = where + r.error;
  return r;
}

}  // namespace ema::drivers::udp
