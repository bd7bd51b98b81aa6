# drivers/clock_sync/: the remote clock (a tracking computer's) against the controller's, from one-way
# timestamps. Pure (no OS headers): both position sources and their tests share it. host_clock.hpp alone,
# header only, reads this host's clocks.
add_library(ema_clock_sync STATIC clock_offset_estimator.cpp timestamp_mapper.cpp)
target_include_directories(ema_clock_sync PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ema_clock_sync PRIVATE ema_warnings)

if(EMA_BUILD_TESTS)
  ema_add_gtest(drivers_clock_sync_test SOURCES tests/test_clock_offset_estimator.cpp LIBS ema_clock_sync)
endif()
