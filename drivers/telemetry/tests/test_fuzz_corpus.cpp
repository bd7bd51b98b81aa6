// The telemetry fuzzer's committed seeds (drivers/telemetry/fuzz/corpus/, written by gen_corpus.py with
// Python's struct and zlib.crc32 from docs/telemetry.md) decode as valid datagrams of the kind and size
// their names say, so the corpus cannot rot silently when the format changes.
#include "drivers/telemetry/telemetry_datagram.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace tlm = ema::drivers::telemetry;

namespace {

TEST(TelemetryDatagram, CommittedFuzzSeedsDecodeAsTheirNamesSay) {
  int samples = 0, events = 0;
  for (const auto& entry : std::filesystem::directory_iterator(EMA_TELEMETRY_CORPUS_DIR)) {
    const std::string name = entry.path().filename().string();
    std::ifstream f(entry.path(), std::ios::binary);
    const std::vector<std::uint8_t> raw((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const tlm::Decoded d = tlm::decode(raw);
    ASSERT_TRUE(d.ok()) << name << ": " << tlm::to_string(d.error);
    if (name.starts_with("event_")) {
      EXPECT_EQ(d.header.kind, tlm::Kind::kEvent) << name;
      ++events;
      continue;
    }
    EXPECT_EQ(d.header.kind, tlm::Kind::kSample) << name;
    ++samples;
    // sample_<axes>axes_<coils>coils.bin: the counts gen_corpus.py wrote.
    int axes = 0, coils = 0;
    if (std::sscanf(name.c_str(), "sample_%daxes_%dcoils", &axes, &coils) == 2) {
      EXPECT_EQ(d.sample.axes, axes) << name;
      EXPECT_EQ(d.sample.coils, coils) << name;
    }
  }
  // gen_corpus.py: 3 axis counts x 3 coil counts and one faulted sample; four events.
  EXPECT_EQ(samples, 10);
  EXPECT_EQ(events, 4);
}

}  // namespace
