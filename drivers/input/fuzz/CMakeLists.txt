# libFuzzer target for the evdev event decoder (clang only; EMA_BUILD_FUZZERS=ON). drivers/input/fuzz/run.sh
# builds and runs it.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "EMA_BUILD_FUZZERS needs clang (-fsanitize=fuzzer); configure with CMAKE_CXX_COMPILER=clang++")
endif()

set(EMA_INPUT_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -g -O1)

add_executable(fuzz_input_events fuzz_input_events.cpp ../event_decoder.cpp ../joystick_config.cpp)
target_include_directories(fuzz_input_events PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(fuzz_input_events PRIVATE ${EMA_INPUT_FUZZ_FLAGS})
target_link_options(fuzz_input_events PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_input_events PRIVATE ema_hal ema_warnings)
