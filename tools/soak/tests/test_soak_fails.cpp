// The whole soak fails, naming the invariant, when the system under it is broken: here the tracker's NaN
// positions are hidden from the loop (a relay between the simulated tracker and the loop repeats the last
// finite position instead), so the supervisor never sees the injected position-non-finite fault, the
// loop keeps driving the coils, and the soak must stop at the first cycle past that fault's bound.
#include "hal/position_source.hpp"
#include "tools/soak/soak_run.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>

namespace ema::soak {
namespace {

/// Repeats the last finite position in place of a non-finite one: a tracker link that hides the fault.
class HidingNanPositions final : public hal::PositionSource {
 public:
  explicit HidingNanPositions(hal::PositionSource& tracker) : tracker_(tracker) {}
  std::optional<control::PositionMeasurement> poll() override {
    std::optional<control::PositionMeasurement> m = tracker_.poll();
    if (!m) return m;
    if (m->position_m.allFinite()) last_m_ = m->position_m;
    else m->position_m = last_m_;
    return m;
  }
  hal::PositionSourceStats stats() const override { return tracker_.stats(); }

 private:
  hal::PositionSource& tracker_;
  control::AxisVector last_m_ = control::AxisVector::Zero();
};

SoakOptions one_segment() {
  SoakOptions o;
  o.scenarios = {std::string(EMA_CONFIG_DIR) + "/feasible_eq29_1d.toml"};
  o.hours = 1e-3;  // shorter than a segment: exactly one runs
  o.seed = 7;
  o.kinds = {FaultKind::kPositionNonFinite};  // a segment of about 15 s
  o.csv_dir = std::filesystem::temp_directory_path().string();
  return o;
}

TEST(SoakFails, OneSegmentOfTheShippedSystemPasses) {
  // The baseline: the same segment without the relay passes, or the failure below proves nothing.
  const SoakReport r = run_soak(one_segment());
  ASSERT_FALSE(r.violation.has_value()) << format_report(r, one_segment());
  EXPECT_EQ(r.segments, 1u);
  EXPECT_EQ(r.kinds[static_cast<std::size_t>(FaultKind::kPositionNonFinite)].injections, 1u);
  EXPECT_EQ(r.kinds[static_cast<std::size_t>(FaultKind::kPositionNonFinite)].detections, 1u);
  EXPECT_EQ(r.resets, 1u);
  EXPECT_EQ(r.rearms, 1u);
}

TEST(SoakFails, FaultHiddenFromTheSupervisorIsNamedAsMissedDetection) {
  SoakOptions o = one_segment();
  o.relay = [](hal::PositionSource& tracker) { return std::make_unique<HidingNanPositions>(tracker); };
  const SoakReport r = run_soak(o);
  ASSERT_TRUE(r.violation.has_value());
  EXPECT_EQ(r.violation->invariant, "detection");
  EXPECT_NE(r.violation->what.find("position-non-finite"), std::string::npos) << r.violation->what;
  EXPECT_NE(format_report(r, o).find("FAILED: invariant \"detection\""), std::string::npos);
}

}  // namespace
}  // namespace ema::soak
