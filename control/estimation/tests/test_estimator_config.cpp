#include "control/estimation/estimator_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace ema::control::estimation {
namespace {

TEST(EstimatorConfig, DefaultsAreValid) { EXPECT_FALSE(EstimatorConfig{}.validate().has_value()); }

TEST(EstimatorConfig, ErrorNamesFieldValueAndRange) {
  EstimatorConfig cfg;
  cfg.measurement_sigma_m = 1.0;
  const auto err = cfg.validate();
  ASSERT_TRUE(err.has_value());
  EXPECT_STREQ(err->field, "measurement_sigma_m");
  EXPECT_EQ(err->message(), "EstimatorConfig.measurement_sigma_m = 1 is outside [1e-07, 0.01]");
}

// The heart rate is a prior inside the tracker's range (default 0.8 .. 2 Hz), which lies in 0.3 .. 4 Hz.
TEST(EstimatorConfig, HeartRatePriorMustLieInsideItsRange) {
  EstimatorConfig cfg;
  cfg.heart_rate_hz = 2.5;
  auto err = cfg.validate();
  ASSERT_TRUE(err.has_value());
  EXPECT_EQ(err->message(), "EstimatorConfig.heart_rate_hz = 2.5 is outside [0.8, 2]");
  cfg.heart_rate_max_hz = 3.0;
  EXPECT_FALSE(cfg.validate().has_value());
}

TEST(EstimatorConfig, HeartRateRangeMustBeOrderedAndWithinPhysiology) {
  EstimatorConfig cfg;
  cfg.heart_rate_max_hz = 0.7;  // below the minimum 0.8
  auto err = cfg.validate();
  ASSERT_TRUE(err.has_value());
  EXPECT_EQ(err->message(), "EstimatorConfig.heart_rate_max_hz = 0.7 is outside [0.8, 4]");
  cfg = EstimatorConfig{};
  cfg.heart_rate_min_hz = 0.1;
  err = cfg.validate();
  ASSERT_TRUE(err.has_value());
  EXPECT_STREQ(err->field, "heart_rate_min_hz");
  // min = max fixes the rate: valid.
  cfg = EstimatorConfig{};
  cfg.heart_rate_min_hz = cfg.heart_rate_max_hz = cfg.heart_rate_hz;
  EXPECT_FALSE(cfg.validate().has_value());
}

TEST(EstimatorConfig, HarmonicsAndLockTimeAreRangeChecked) {
  EstimatorConfig cfg;
  cfg.harmonics = kMaxHarmonics + 1;
  auto err = cfg.validate();
  ASSERT_TRUE(err.has_value());
  EXPECT_EQ(err->message(), "EstimatorConfig.harmonics = 3 is outside [1, 2]");
  cfg = EstimatorConfig{};
  cfg.heart_rate_lock_s = 0.1;
  err = cfg.validate();
  ASSERT_TRUE(err.has_value());
  EXPECT_EQ(err->message(), "EstimatorConfig.heart_rate_lock_s = 0.1 is outside [0.2, 1000]");
}

TEST(EstimatorConfig, HistoryMustCoverTheLatency) {
  // 30 ms latency at 1 kHz reaches back 30 cycles, plus the cycle the frame falls in and the head
  // slot: at least 32 slots.
  EstimatorConfig cfg;
  cfg.history_capacity = 31;
  const auto err = cfg.validate();
  ASSERT_TRUE(err.has_value());
  EXPECT_STREQ(err->field, "history_capacity");
  EXPECT_DOUBLE_EQ(err->min, 32.0);
  cfg.history_capacity = 32;
  EXPECT_FALSE(cfg.validate().has_value());
}

TEST(EstimatorConfig, NonFiniteValueIsRefused) {
  EstimatorConfig cfg;
  cfg.measurement_sigma_m = std::nan("");
  const auto err = cfg.validate();
  ASSERT_TRUE(err.has_value());
  EXPECT_STREQ(err->field, "measurement_sigma_m");
}

TEST(EstimatorConfig, UndampedPlantIsRefused) {
  EstimatorConfig cfg;
  cfg.plant.a1 = 0.0;
  const auto err = cfg.validate();
  ASSERT_TRUE(err.has_value());
  EXPECT_STREQ(err->field, "plant.a1");
}

TEST(EstimatorConfig, DefaultGateIsChiSquare999PerAxisCount) {
  // 99.9 % points of chi-square: 1 dof 10.83, 3 dof 16.27 (standard tables).
  EstimatorConfig cfg;
  cfg.axes = 1;
  EXPECT_NEAR(cfg.effective_gate_nis(), 10.83, 0.01);
  cfg.axes = 3;
  EXPECT_NEAR(cfg.effective_gate_nis(), 16.27, 0.01);
  cfg.gate_nis = 25.0;
  EXPECT_DOUBLE_EQ(cfg.effective_gate_nis(), 25.0);
}

}  // namespace
}  // namespace ema::control::estimation
