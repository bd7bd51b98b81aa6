// The OpenIGTLink fuzzer's committed seeds (drivers/igtl/fuzz/corpus/, packed by Debian's library through
// make_corpus.cpp) decode as valid messages of the type their first byte selects, so the corpus cannot rot
// silently when the decoder changes. Each seed is the harness's type byte, the message, and a last byte
// whose low three bits are non-zero (the harness then rewrites the CRC, which is already right).
#include "drivers/igtl/igtl_decoder.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace ema::drivers::igtl {
namespace {

TEST(IgtlDecoder, CommittedFuzzSeedsDecodeToTheirPose) {
  int seen = 0;
  for (const auto& entry : std::filesystem::directory_iterator(EMA_IGTL_CORPUS_DIR)) {
    const std::string name = entry.path().filename().string();
    std::ifstream f(entry.path(), std::ios::binary);
    const std::vector<std::uint8_t> raw((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    ASSERT_GT(raw.size(), 2 + kHeaderBytes) << name;
    EXPECT_NE(raw.back() & 7, 0) << name << ": the harness would keep a mutated CRC";
    IgtlDecoder any({static_cast<MessageKind>(raw[0] % 3), "", ""});
    const DecodedMessage m = any.decode(std::span<const std::uint8_t>(raw.data() + 1, raw.size() - 2));
    ASSERT_TRUE(m.ok()) << name << ": " << to_string(m.error);
    // make_corpus.cpp's translation; 12.5, -7.25 and 40 are exact in float32.
    EXPECT_EQ(m.pose.position, Eigen::Vector3d(12.5, -7.25, 40.0)) << name;
    ++seen;
  }
  EXPECT_EQ(seen, 5);  // make_corpus.cpp's seeds
}

}  // namespace
}  // namespace ema::drivers::igtl
