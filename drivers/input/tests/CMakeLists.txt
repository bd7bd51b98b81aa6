# drivers/input/ unit tests: the pure decoder, the configuration, and the driver reading recorded event
# streams through a pipe (there is no uinput on the build machines).
ema_add_gtest(drivers_input_unit_test
  SOURCES test_event_decoder.cpp test_joystick_config.cpp test_evdev_joystick_pipe.cpp test_fuzz_corpus.cpp
  LIBS ema_input)
# EMA_INPUT_CORPUS_DIR: the fuzzer's committed seeds (drivers/input/fuzz/make_corpus.py).
target_compile_definitions(drivers_input_unit_test PRIVATE
  EMA_INPUT_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  EMA_INPUT_CORPUS_DIR="${PROJECT_SOURCE_DIR}/drivers/input/fuzz/corpus")

# ReopeningJoystick over a FIFO; its own executable, since it counts every allocation of the process
# (tests/support/counting_new.hpp replaces operator new).
ema_add_gtest(drivers_input_reopen_test
  SOURCES test_reopening_joystick.cpp
  LIBS ema_input)
