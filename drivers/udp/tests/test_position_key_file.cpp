// The key file: read when it is exactly 32 bytes of mode 0600 or 0400 owned by this user (or root), and
// every other case refused with the file named and what is wrong.
#include "drivers/udp/position_datagram.hpp"
#include "drivers/udp/position_key_file.hpp"
#include "drivers/udp/tests/test_key.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

namespace {

using namespace ema::drivers::udp;

// A key file in the test's temporary directory holding bytes first, first + 1, ... (n of them).
std::string write_key(const std::string& name, std::size_t n, mode_t mode, std::uint8_t first = 0) {
  const std::string path = ::testing::TempDir() + "key_" + std::to_string(::getpid()) + "_" + name;
  std::remove(path.c_str());
  {
    std::ofstream f(path, std::ios::binary);
    for (std::size_t i = 0; i < n; ++i) f.put(static_cast<char>(first + i));
  }
  ::chmod(path.c_str(), mode);
  return path;
}

TEST(drivers_udp_KeyFile, ThirtyTwoBytesOfMode0600AreTheKey) {
  const std::string path = write_key("ok", 32, 0600);
  auto r = load_key_file(path);
  ASSERT_TRUE(r.key) << r.error;
  // The key read is the bytes written: a datagram signed with the same bytes from memory verifies.
  const auto same = ema::drivers::udp::testing::counting_key();
  std::array<std::uint8_t, kDatagramMacLen> b{};
  encode(PositionDatagram{}, *same, b);
  EXPECT_TRUE(decode(b, r.key.get()).ok());
  EXPECT_TRUE(load_key_file(write_key("ro", 32, 0400)).key);  // read-only for the owner: allowed too
  std::remove(path.c_str());
}

TEST(drivers_udp_KeyFile, MissingFileIsNamed) {
  const std::string path = ::testing::TempDir() + "no_such_key_" + std::to_string(::getpid());
  const auto r = load_key_file(path);
  EXPECT_FALSE(r.key);
  EXPECT_NE(r.error.find(path), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("not found"), std::string::npos) << r.error;
}

TEST(drivers_udp_KeyFile, ShortFileIsRefusedWithItsLength) {
  const std::string path = write_key("short", 16, 0600);
  const auto r = load_key_file(path);
  EXPECT_FALSE(r.key);
  EXPECT_NE(r.error.find(path), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("16 bytes; a key file holds exactly 32 bytes"), std::string::npos) << r.error;
  std::remove(path.c_str());
}

TEST(drivers_udp_KeyFile, FileReadableByOthersIsRefusedWithItsMode) {
  const std::string path = write_key("open", 32, 0644);
  const auto r = load_key_file(path);
  EXPECT_FALSE(r.key);
  EXPECT_NE(r.error.find(path), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("mode 0644: open to group or others; allowed 0600 or 0400"), std::string::npos) << r.error;
  EXPECT_FALSE(load_key_file(write_key("group", 32, 0640)).key);
  EXPECT_FALSE(load_key_file(write_key("exec", 32, 0700)).key);  // neither 0600 nor 0400
  std::remove(path.c_str());
}

TEST(drivers_udp_KeyFile, DirectoryIsNotARegularFile) {
  const auto r = load_key_file(::testing::TempDir());
  EXPECT_FALSE(r.key);
  EXPECT_NE(r.error.find("not a regular file"), std::string::npos) << r.error;
}

}  // namespace
