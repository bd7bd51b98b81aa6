// The wiring diagnosis: swapped, inverted, dead, moved and correct channels.
#include "tools/emactl/wiring.hpp"

#include <gtest/gtest.h>

namespace ema::tools::emactl {
namespace {

// Four coils on two nodes, two channels each.
const std::vector<ChannelId> kMap{{1, 0}, {1, 1}, {2, 0}, {2, 1}};

CoilObservation seen(int coil, double set, std::vector<ChannelReading> r) { return {coil, set, std::move(r)}; }

TEST(EmactlWiring, CorrectBenchPassesEveryCoil) {
  std::vector<CoilObservation> o;
  for (int c = 0; c < 4; ++c) {
    std::vector<ChannelReading> r;
    for (int k = 0; k < 4; ++k) r.push_back({kMap[static_cast<std::size_t>(k)], k == c ? 0.2 : 0.0});
    o.push_back(seen(c, 0.2, r));
  }
  for (const CoilDiagnosis& d : diagnose_wiring(o, kMap)) EXPECT_EQ(d.verdict, WiringVerdict::kOk) << d.text;
}

TEST(EmactlWiring, NamesSwapInversionAndDeadChannel) {
  const std::vector<CoilObservation> o{
      seen(0, 0.2, {{{1, 0}, 0.0}, {{1, 1}, 0.2}, {{2, 0}, 0.0}, {{2, 1}, 0.0}}),   // drives coil 1's channel
      seen(1, 0.2, {{{1, 0}, 0.2}, {{1, 1}, 0.0}, {{2, 0}, 0.0}, {{2, 1}, 0.0}}),   // drives coil 0's channel
      seen(2, 0.2, {{{1, 0}, 0.0}, {{1, 1}, 0.0}, {{2, 0}, -0.2}, {{2, 1}, 0.0}}),  // inverted
      seen(3, 0.2, {{{1, 0}, 0.0}, {{1, 1}, 0.0}, {{2, 0}, 0.0}, {{2, 1}, 0.0}}),   // dead
  };
  const auto d = diagnose_wiring(o, kMap);
  EXPECT_EQ(d[0].verdict, WiringVerdict::kSwapped);
  EXPECT_EQ(d[0].swapped_with, 1);
  EXPECT_EQ(d[1].verdict, WiringVerdict::kSwapped);
  EXPECT_EQ(d[1].swapped_with, 0);
  EXPECT_EQ(d[2].verdict, WiringVerdict::kInverted);
  EXPECT_EQ(d[3].verdict, WiringVerdict::kDead);
  EXPECT_NE(d[0].text.find("swapped with coil 1"), std::string::npos) << d[0].text;
}

TEST(EmactlWiring, SetpointDrivingAnUnconfiguredChannelIsMovedNotSwapped) {
  const std::vector<CoilObservation> o{seen(0, 0.2, {{{1, 0}, 0.0}, {{3, 2}, 0.2}})};
  const auto d = diagnose_wiring(o, kMap);
  EXPECT_EQ(d[0].verdict, WiringVerdict::kMoved);
  ASSERT_TRUE(d[0].observed);
  EXPECT_EQ(d[0].observed->node_id, 3);
}

TEST(EmactlWiring, SecondChannelFollowingTooIsCrosstalk) {
  // 0.05 A on another channel is above 10 % of a 0.2 A setpoint (0.02 A) and above the 0.03 A noise.
  const std::vector<CoilObservation> o{seen(0, 0.2, {{{1, 0}, 0.2}, {{1, 1}, 0.05}})};
  EXPECT_EQ(diagnose_wiring(o, kMap)[0].verdict, WiringVerdict::kCrosstalk);
}

TEST(EmactlWiring, QuantizationNoiseOnOtherChannelsIsNotCrosstalk) {
  // One count (0.01 A) on a neighbour: below the 0.03 A noise threshold.
  const std::vector<CoilObservation> o{seen(0, 0.2, {{{1, 0}, 0.2}, {{1, 1}, 0.01}})};
  EXPECT_EQ(diagnose_wiring(o, kMap)[0].verdict, WiringVerdict::kOk);
}

}  // namespace
}  // namespace ema::tools::emactl
