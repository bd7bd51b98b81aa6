// The bus view's reading of heartbeats: one node per ID, and two nodes answering with one ID.
#include "tools/emactl/bus_view.hpp"
#include "tools/emactl/scan.hpp"

#include <gtest/gtest.h>

namespace ema::tools::emactl {
namespace {

using namespace drivers::can;

CanLinkConfig link_of(std::vector<std::uint8_t> ids) {
  CanLinkConfig l;
  l.node_ids = ids;
  for (std::uint8_t id : ids) l.coils.push_back({id, 0});
  return l;
}

void heartbeats(BusView& v, std::uint8_t id, int n, double t0, double period, int copies) {
  for (int k = 0; k < n; ++k)
    for (int c = 0; c < copies; ++c)
      v.on_frame(encode(Heartbeat{id, NodeState::kPreOperational, 0, static_cast<std::uint8_t>(k % 15)}), t0 + k * period);
  for (int c = 0; c < copies; ++c) v.on_frame(encode(Status{id, 0, 0, 35, 0, 192, 0}), t0);
}

TEST(EmactlBusView, OneNodePerIdPassesTheScan) {
  BusView v(0x7F, 0.01, 1e6, 5e6);
  heartbeats(v, 1, 3, 0.0, 0.1, 1);
  heartbeats(v, 2, 3, 0.0, 0.1, 1);
  EXPECT_TRUE(judge_scan(v, link_of({1, 2}), 0.3, false).empty());
}

TEST(EmactlBusView, TwoNodesWithOneIdAreADuplicateAndAMissingNodeIsNamed) {
  // Node 2 answers twice with each counter (two producers started together); node 3 is silent.
  BusView v(0x7F, 0.01, 1e6, 5e6);
  heartbeats(v, 1, 3, 0.0, 0.1, 1);
  heartbeats(v, 2, 3, 0.0, 0.1, 2);
  const auto f = judge_scan(v, link_of({1, 2, 3}), 0.3, false);
  bool dup = false, missing = false;
  for (const auto& x : f) {
    dup = dup || (x.kind == "duplicate" && x.node_id == 2);
    missing = missing || (x.kind == "missing" && x.node_id == 3);
    EXPECT_NE(x.node_id, 1) << x.text;
  }
  EXPECT_TRUE(dup);
  EXPECT_TRUE(missing);
}

TEST(EmactlBusView, UnexpectedNodeAndCorruptedHeartbeatAreCounted) {
  BusView v(0x7F, 0.01, 1e6, 5e6);
  heartbeats(v, 1, 3, 0.0, 0.1, 1);
  heartbeats(v, 9, 3, 0.0, 0.1, 1);
  Frame bad = encode(Heartbeat{1, NodeState::kPreOperational, 0, 3});
  bad.data[4] ^= 0xFF;
  v.on_frame(bad, 0.35);
  EXPECT_EQ(v.nodes().at(1).e2e_wrong_crc, 1U);
  const auto f = judge_scan(v, link_of({1}), 0.3, false);
  // Findings come node by node: node 1's CRC failure, then node 9, which is not configured.
  ASSERT_EQ(f.size(), 2U);
  EXPECT_EQ(f[0].kind, "e2e");
  EXPECT_EQ(f[0].node_id, 1);
  EXPECT_EQ(f[1].kind, "unexpected");
  EXPECT_EQ(f[1].node_id, 9);
}

}  // namespace
}  // namespace ema::tools::emactl
