// The CAN fuzzers' committed seeds (drivers/fuzz/corpus/<target>/) are valid inputs for the product's
// decoders: written by drivers/fuzz/make_can_corpus.py with Python's struct and the independent E2E
// reference, each decodes without a fix-up and re-encodes through the C++ encoder to the same bytes. So
// the corpus cannot rot silently when the protocol changes, and the two encoders check each other.
#include "drivers/can/candump.hpp"
#include "drivers/can/driver_supervisor.hpp"
#include "drivers/can/protocol.hpp"
#include "drivers/can/socketcan.hpp"
#include "drivers/fuzz/can_fuzz_input.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

namespace ema::drivers::can {
namespace {

struct Seed {
  std::string name;
  std::vector<std::uint8_t> bytes;
};

std::vector<Seed> seeds(const std::string& target) {
  std::vector<Seed> out;
  const std::filesystem::path dir = std::filesystem::path(EMA_CAN_CORPUS_DIR) / target;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    std::ifstream f(entry.path(), std::ios::binary);
    out.push_back({entry.path().filename().string(),
                   std::vector<std::uint8_t>(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>())});
  }
  return out;
}

// The frame after the mode byte; the seed must hold exactly one.
Frame only_frame(const Seed& s) {
  EXPECT_GE(s.bytes.size(), 1 + fuzz::kFrameHeaderLen) << s.name;
  if (s.bytes.size() < 1 + fuzz::kFrameHeaderLen) return Frame{};
  const fuzz::TakenFrame t = fuzz::take_frame(s.bytes.data() + 1, s.bytes.size() - 1);
  EXPECT_EQ(t.used, s.bytes.size() - 1) << s.name << ": bytes after the frame";
  return t.frame;
}

bool same_frame(const Frame& a, const Frame& b) {
  return a.id == b.id && a.len == b.len && a.fd == b.fd &&
         std::memcmp(a.data.data(), b.data.data(), a.len) == 0;
}

// Every seed of target decodes as valid and the decoded message encodes to the seed's frame.
template <class T, class Decode>
void expect_valid_frames(const std::string& target, Decode decode) {
  const std::vector<Seed> all = seeds(target);
  ASSERT_FALSE(all.empty()) << target;
  for (const Seed& s : all) {
    const Frame f = only_frame(s);
    const Decoded<T> d = decode(f);
    EXPECT_TRUE(d.ok()) << target << "/" << s.name << ": " << to_string(d.error);
    EXPECT_TRUE(same_frame(encode(d.message), f)) << target << "/" << s.name << ": re-encoded differently";
  }
}

TEST(drivers_FuzzCorpus, SetpointGroupSeedsDecode) {
  expect_valid_frames<SetpointGroup>("setpoint_group", decode_setpoint_group);
}
TEST(drivers_FuzzCorpus, SetpointFdSeedsDecode) { expect_valid_frames<SetpointFd>("setpoint_fd", decode_setpoint_fd); }
TEST(drivers_FuzzCorpus, SyncSeedsDecode) { expect_valid_frames<Sync>("sync", decode_sync); }
TEST(drivers_FuzzCorpus, NmtSeedsDecode) { expect_valid_frames<Nmt>("nmt", decode_nmt); }
TEST(drivers_FuzzCorpus, HeartbeatSeedsDecode) { expect_valid_frames<Heartbeat>("heartbeat", decode_heartbeat); }
TEST(drivers_FuzzCorpus, StatusSeedsDecode) { expect_valid_frames<Status>("status", decode_status); }
TEST(drivers_FuzzCorpus, EmcySeedsDecode) { expect_valid_frames<Emcy>("emcy", decode_emcy); }

// The supervisor's seeds are streams from the harness's link (nodes 1, 2, 3, 127; controller 0x7E), each
// identifier's counters 0, 1, 2, ...: every frame is accepted, none counted as rejected or unknown. The
// two started by the controller (mode kExpectStart) ask for what docs/can-protocol.md (NMT states) says:
// nodes reporting boot-up then operational get a start each (bits 0..3); nodes reporting STOPPED with
// the watchdog latch of a lost controller get a reset each, and a start on their boot-up after it.
TEST(drivers_FuzzCorpus, SupervisorSeedsAreAcceptedStreams) {
  const std::map<std::string, std::pair<std::uint32_t, std::uint32_t>> start_reset = {
      {"start_late_nodes", {0xF, 0x0}}, {"start_after_lost_controller", {0xF, 0xF}}};
  CanLinkConfig config;
  config.node_ids = {1, 2, 3, 127};
  config.coils = {{1, 0}, {2, 0}, {3, 15}, {127, 1}};
  config.controller_node_id = 0x7E;
  const std::vector<Seed> all = seeds("supervisor");
  ASSERT_FALSE(all.empty());
  for (const Seed& s : all) {
    DriverSupervisor sup(config);
    ASSERT_FALSE(s.bytes.empty()) << s.name;
    if ((s.bytes[0] & fuzz::kExpectStart) != 0) sup.expect_start();
    if ((s.bytes[0] & fuzz::kExpectRestart) != 0) sup.expect_restart();
    std::size_t at = 1, frames = 0;
    std::int64_t t = 0;
    while (at < s.bytes.size()) {
      const fuzz::TakenFrame taken = fuzz::take_frame(s.bytes.data() + at, s.bytes.size() - at);
      ASSERT_GT(taken.used, 0U) << s.name << ": a partial frame header at byte " << at;
      sup.on_frame(taken.frame, t);
      t += 1'000'000;
      at += taken.used;
      ++frames;
    }
    const RxCounters& rx = sup.counters();
    EXPECT_EQ(rx.frames, frames) << s.name;
    EXPECT_EQ(rx.unknown_id + rx.wrong_length + rx.bad_value, 0U) << s.name;
    EXPECT_EQ(rx.e2e_wrong_crc + rx.e2e_wrong_sequence + rx.e2e_repeated + rx.e2e_lost, 0U) << s.name;
    const hal::DriverReport& r = sup.update(t);
    EXPECT_EQ(r.e2e_rejected + r.rx_unknown + r.foreign_sender, 0U) << s.name;
    const auto expected = start_reset.contains(s.name) ? start_reset.at(s.name) : std::make_pair(0U, 0U);
    EXPECT_EQ(sup.take_nodes_to_start(), expected.first) << s.name;
    EXPECT_EQ(sup.take_nodes_to_reset(), expected.second) << s.name;
  }
}

// Each error-frame seed is the error class (4 bytes, little-endian) and 8 data bytes (linux/can/error.h)
// of the bus event its name says.
TEST(drivers_FuzzCorpus, ErrorFrameSeedsDecodeToTheirEvent) {
  const std::map<std::string, bool BusEvent::*> flag = {
      {"bus_off", &BusEvent::bus_off},          {"restarted", &BusEvent::restarted},
      {"tx_timeout", &BusEvent::tx_timeout},    {"error_passive", &BusEvent::error_passive},
      {"warning", &BusEvent::error_warning},    {"back_to_active", &BusEvent::back_to_active},
  };
  const std::vector<Seed> all = seeds("error_frame");
  ASSERT_EQ(all.size(), flag.size());
  for (const Seed& s : all) {
    ASSERT_EQ(s.bytes.size(), 12U) << s.name;
    std::uint32_t can_class = 0;
    for (int k = 3; k >= 0; --k) can_class = (can_class << 8) | s.bytes[static_cast<std::size_t>(k)];
    std::uint8_t data[8];
    std::memcpy(data, s.bytes.data() + 4, sizeof data);
    const auto it = flag.find(s.name);
    ASSERT_NE(it, flag.end()) << s.name;
    EXPECT_TRUE(decode_error_frame(can_class, data).*(it->second)) << s.name;
  }
}

// Each candump seed parses to a protocol frame that decodes, and prints back as the same line.
TEST(drivers_FuzzCorpus, CandumpSeedsParseToValidFrames) {
  const std::vector<Seed> all = seeds("candump");
  ASSERT_FALSE(all.empty());
  for (const Seed& s : all) {
    const std::string line(s.bytes.begin(), s.bytes.end());
    const std::optional<Frame> f = parse_candump(line);
    ASSERT_TRUE(f.has_value()) << s.name << ": " << line;
    DecodeError e = DecodeError::kWrongId;
    switch (classify(f->id).kind) {
      case MessageKind::kSetpointGroup: e = decode_setpoint_group(*f).error; break;
      case MessageKind::kSetpointFd: e = decode_setpoint_fd(*f).error; break;
      case MessageKind::kSync: e = decode_sync(*f).error; break;
      case MessageKind::kHeartbeat: e = decode_heartbeat(*f).error; break;
      case MessageKind::kStatus: e = decode_status(*f).error; break;
      default: break;
    }
    EXPECT_EQ(e, DecodeError::kNone) << s.name << ": " << to_string(e);
    // "(stamp) interface frame", the direction flag after it not printed back.
    const std::size_t open = line.find('('), close = line.find(')'), space = line.find(' ', close + 2);
    const std::string interface = line.substr(close + 2, space - close - 2);
    const double stamp = std::stod(line.substr(open + 1, close - open - 1));
    EXPECT_EQ(format_candump(*f, stamp, interface), line.substr(0, line.find(' ', space + 1))) << s.name;
  }
}

}  // namespace
}  // namespace ema::drivers::can
