#include "control/estimation/estimator_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace ema::control::estimation {
namespace {

TEST(EstimatorConfig, DefaultsAreValid) { EXPECT_FALSE(EstimatorConfig{}.validate().has_value()); }

TEST(EstimatorConfig, ErrorNamesFieldValueAndRange) {
  EstimatorConfig cfg;
  cfg.heart_rate_hz = 10.0;
  const auto err = cfg.validate();
  ASSERT_TRUE(err.has_value());
  EXPECT_STREQ(err->field, "heart_rate_hz");
  EXPECT_EQ(err->message(), "EstimatorConfig.heart_rate_hz = 10 is outside [0.3, 4]");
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
