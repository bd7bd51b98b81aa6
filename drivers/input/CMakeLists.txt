# drivers/input/: the operator's joystick through Linux evdev.
# ema_input_decode: the pure event decoder and the configuration (no system calls), shared by the driver,
# the tests and the fuzzer. ema_input: hal::Joystick over a /dev/input/eventN descriptor, and the same
# opened again by path after a loss.
add_library(ema_input_decode STATIC event_decoder.cpp joystick_config.cpp)
target_include_directories(ema_input_decode PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ema_input_decode PUBLIC ema_hal PRIVATE ema_warnings)

add_library(ema_input STATIC evdev_joystick.cpp reopening_joystick.cpp)
target_link_libraries(ema_input PUBLIC ema_input_decode Threads::Threads PRIVATE ema_warnings)

if(EMA_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(EMA_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
