# libFuzzer target for the OpenIGTLink decoder (clang only; EMA_BUILD_FUZZERS=ON). drivers/igtl/fuzz/run.sh
# builds it and runs it from the committed corpus (corpus/: valid messages of each type).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "EMA_BUILD_FUZZERS needs clang (-fsanitize=fuzzer); configure with CMAKE_CXX_COMPILER=clang++")
endif()
set(EMA_IGTL_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -g -O1)
add_executable(fuzz_igtl_decoder fuzz_igtl_decoder.cpp ../igtl_decoder.cpp)
target_include_directories(fuzz_igtl_decoder PRIVATE ${PROJECT_SOURCE_DIR})
target_include_directories(fuzz_igtl_decoder SYSTEM PRIVATE ${OpenIGTLink_INCLUDE_DIRS})
target_compile_options(fuzz_igtl_decoder PRIVATE ${EMA_IGTL_FUZZ_FLAGS})
target_link_options(fuzz_igtl_decoder PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_igtl_decoder PRIVATE OpenIGTLink Eigen3::Eigen ema_warnings)
