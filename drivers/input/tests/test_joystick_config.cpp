#include "drivers/input/joystick_config.hpp"

#include <gtest/gtest.h>

namespace ema::drivers::input {
namespace {

void expect_error(const JoystickConfig& c, const std::string& field, const std::string& value) {
  const auto err = c.validate();
  ASSERT_TRUE(err.has_value()) << field;
  EXPECT_EQ(err->field, field);
  EXPECT_EQ(err->value, value);
  EXPECT_FALSE(err->range.empty());
  EXPECT_EQ(err->message(), err->field + " = " + err->value + ": allowed " + err->range);
}

TEST(input_JoystickConfig, TheDefaultsAreValid) { EXPECT_FALSE(JoystickConfig{}.validate().has_value()); }

TEST(input_JoystickConfig, EachInvalidValueIsNamedWithItsRange) {
  JoystickConfig c;
  c.device = "event0";
  expect_error(c, "joystick.device", "\"event0\"");

  c = {};
  c.axes[1].code = 0x40;  // ABS_MAX is 0x3f
  expect_error(c, "joystick.axes[1].code", "64");

  c = {};
  c.axes[1].code = c.axes[0].code;
  expect_error(c, "joystick.axes[1].code", "0");

  c = {};
  c.axes[0].dead_zone = 0.95;
  expect_error(c, "joystick.axes[0].dead_zone", "0.95");

  c = {};
  c.axes[0].min = 0;
  expect_error(c, "joystick.axes[0].max", "(missing)");

  c = {};
  c.axes[0].min = 100;
  c.axes[0].max = 100;
  expect_error(c, "joystick.axes[0].max", "100");

  c = {};
  c.axes[0].min = 0;
  c.axes[0].max = 1023;
  c.axes[0].center = 1023;
  expect_error(c, "joystick.axes[0].center", "1023");

  c = {};
  c.deadman_code = -2;
  expect_error(c, "joystick.deadman_code", "-2");

  c = {};
  c.reset_code = c.deadman_code;
  expect_error(c, "joystick.reset_code", "288");

  c = {};
  c.silence_timeout_ns = -1;
  expect_error(c, "joystick.silence_timeout_ns", "-1");
}

}  // namespace
}  // namespace ema::drivers::input
