# drivers/input/ unit tests: the pure decoder, the configuration, and the driver reading recorded event
# streams through a pipe (there is no uinput on the build machines).
ema_add_gtest(drivers_input_unit_test
  SOURCES test_event_decoder.cpp test_joystick_config.cpp test_evdev_joystick_pipe.cpp
  LIBS ema_input)
target_compile_definitions(drivers_input_unit_test PRIVATE
  EMA_INPUT_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")

# A short run of the event-decoder fuzzer (builds it with clang for the build machine in its own
# directory, so the host build runs it and a cross build does not register it).
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME input.fuzz_events COMMAND bash ${PROJECT_SOURCE_DIR}/drivers/input/fuzz/run.sh 5)
  set_tests_properties(input.fuzz_events PROPERTIES TIMEOUT 1200
                       ENVIRONMENT "EMA_INPUT_FUZZ_BUILD_DIR=${CMAKE_BINARY_DIR}/fuzz-input")
endif()

# ReopeningJoystick over a FIFO; its own executable, since it counts every allocation of the process
# (tests/support/counting_new.hpp replaces operator new).
ema_add_gtest(drivers_input_reopen_test
  SOURCES test_reopening_joystick.cpp
  LIBS ema_input)
