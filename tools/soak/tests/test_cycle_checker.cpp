// The soak's checker fails, naming the invariant, on rows that break it: each test feeds it the cycles of
// a one-axis scenario by hand and breaks one thing. Expected limits come from the configuration in
// config/axes_1d.toml (two coils of +/-2.5e-3 T/m/A, 5 A each) and the requirement's cap of 1e-2 T/m.
#include "firmware/supervisor.hpp"
#include "tools/soak/cycle_checker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace ema::soak {
namespace {

using firmware::SupervisorState;

firmware::Scenario one_axis() { return firmware::load_scenario(std::string(EMA_CONFIG_DIR) + "/feasible_eq29_1d.toml"); }

/// One heartbeat loss at 1 s, cleared at 1.5 s; the operator resets at 1.8 s and re-arms at 2.2 s.
SegmentPlan heartbeat_plan() {
  SegmentPlan p;
  p.duration_s = 3.0;
  p.injections.push_back(Injection{FaultKind::kHeartbeatStop, 1.0, 1.5, 1.6, 1.8, 2.2});
  return p;
}

class CheckerTest : public ::testing::Test {
 protected:
  firmware::Scenario cfg = one_axis();
  SegmentPlan plan = heartbeat_plan();
  CycleChecker checker{cfg, plan};
  std::int64_t cycle = 0;
  control::CoilVector delivered = control::CoilVector::Zero(2);

  /// A clean row of the next cycle in state s.
  firmware::LogRow row(SupervisorState s, std::uint32_t faults = 0) {
    firmware::LogRow r;
    r.record.t_ns = cycle * 1'000'000;
    r.record.axes = 1;
    r.record.coils = 2;
    r.record.state = static_cast<std::uint8_t>(s);
    r.record.fault_flags = faults;
    r.truth = firmware::PlantTruth{};
    return r;
  }
  std::optional<Violation> feed(const firmware::LogRow& r) {
    ++cycle;
    return checker.check(r, delivered);
  }
  /// Tracking with a clean row each cycle up to (not including) t_s; the first violation, if any.
  std::optional<Violation> track_until(double t_s) {
    while (static_cast<double>(cycle) * 1e-3 < t_s - 1e-9)
      if (auto v = feed(row(SupervisorState::kTracking))) return v;
    return std::nullopt;
  }
};

TEST_F(CheckerTest, CleanTrackingPasses) { EXPECT_FALSE(track_until(0.5).has_value()); }

TEST_F(CheckerTest, LoggedGradientAboveTheCapIsNamed) {
  firmware::LogRow r = row(SupervisorState::kTracking);
  r.record.u_tpm[0] = 1.1e-2;  // 10 % above 1e-2 T/m
  const auto v = feed(r);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->invariant, "cap");
  EXPECT_EQ(v->cycle, 0);
}

TEST_F(CheckerTest, DeliveredCurrentsWhoseGradientExceedsTheCapAreNamed) {
  // A i = 2.5e-3 * 2.2 - (-2.5e-3) * 2.2 = 1.1e-2 T/m, although the row logs u = 0.
  delivered << 2.2, -2.2;
  const auto v = feed(row(SupervisorState::kTracking));
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->invariant, "cap");
  EXPECT_NE(v->what.find("delivered"), std::string::npos);
}

TEST_F(CheckerTest, CoilBeyondItsLimitIsNamed) {
  // Equal currents make no gradient (A i = 0) but 5.5 A exceeds the 5 A limit.
  delivered << 5.5, 5.5;
  const auto v = feed(row(SupervisorState::kTracking));
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->invariant, "coil-limit");
}

TEST_F(CheckerTest, NonFiniteGradientIsNamed) {
  firmware::LogRow r = row(SupervisorState::kTracking);
  r.record.u_tpm[0] = std::numeric_limits<double>::quiet_NaN();
  const auto v = feed(r);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->invariant, "non-finite");
  EXPECT_NE(v->what.find("u_tpm"), std::string::npos);
}

TEST_F(CheckerTest, NanVelocityEstimateWithoutItsInjectionIsNamed) {
  firmware::LogRow r = row(SupervisorState::kTracking);
  r.record.vhat_mps[0] = std::numeric_limits<double>::quiet_NaN();
  const auto v = feed(r);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->invariant, "non-finite");
}

TEST_F(CheckerTest, CurrentInTheCycleAfterTheLatchIsNamed) {
  ASSERT_FALSE(track_until(1.0).has_value());
  delivered << 1.0, -1.0;
  // The latching cycle may still carry the last setpoints (the 2-cycle budget) ...
  ASSERT_FALSE(feed(row(SupervisorState::kFault, firmware::kFaultDriverHeartbeat)).has_value());
  // ... the next may not.
  const auto v = feed(row(SupervisorState::kFault, firmware::kFaultDriverHeartbeat));
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->invariant, "zero-current");
  EXPECT_EQ(v->cycle, 1001);
}

TEST_F(CheckerTest, FaultNotLatchedWithinItsBoundIsNamed) {
  ASSERT_FALSE(track_until(1.0).has_value());
  // The simulated drivers report a silent node at once: the bound is one period (1 ms), so the
  // cycle at 1.002 s, still tracking with nothing latched, is past it.
  std::optional<Violation> v;
  for (int k = 0; k < 3 && !v; ++k) v = feed(row(SupervisorState::kTracking));
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->invariant, "detection");
  EXPECT_EQ(v->cycle, 1002);
}

TEST_F(CheckerTest, OtherBitLatchedFirstIsNamed) {
  ASSERT_FALSE(track_until(1.0).has_value());
  const auto v = feed(row(SupervisorState::kFault, firmware::kFaultBus));
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->invariant, "detection");
}

TEST_F(CheckerTest, FaultWithNothingInjectedIsNamed) {
  ASSERT_FALSE(track_until(0.5).has_value());
  const auto v = feed(row(SupervisorState::kFault, firmware::kFaultPositionOutside));
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->invariant, "unscheduled-fault");
}

TEST_F(CheckerTest, InjectionWhileNotTrackingIsNamed) {
  while (static_cast<double>(cycle) * 1e-3 < 1.0 - 1e-9) ASSERT_FALSE(feed(row(SupervisorState::kIdle)).has_value());
  const auto v = feed(row(SupervisorState::kIdle));
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->invariant, "re-arm");
}

TEST_F(CheckerTest, DetectionResetAndRearmAreCounted) {
  ASSERT_FALSE(track_until(1.0).has_value());
  while (static_cast<double>(cycle) * 1e-3 < 1.8 - 1e-9)
    ASSERT_FALSE(feed(row(SupervisorState::kFault, firmware::kFaultDriverHeartbeat)).has_value());
  ASSERT_FALSE(feed(row(SupervisorState::kWaitingForDrivers)).has_value());
  while (static_cast<double>(cycle) * 1e-3 < 2.2 - 1e-9) ASSERT_FALSE(feed(row(SupervisorState::kIdle)).has_value());
  ASSERT_FALSE(track_until(3.0).has_value());
  EXPECT_FALSE(checker.finish().has_value());
  const KindStats& s = checker.stats()[static_cast<std::size_t>(FaultKind::kHeartbeatStop)];
  EXPECT_EQ(s.injections, 1u);
  EXPECT_EQ(s.detections, 1u);
  EXPECT_EQ(s.max_detect_s, 0.0);  // latched in the injection's own cycle
  EXPECT_EQ(checker.resets(), 1u);
  EXPECT_EQ(checker.rearms(), 1u);
}

}  // namespace
}  // namespace ema::soak
