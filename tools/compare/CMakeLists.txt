# tools/compare/: the estimator and control-law comparison matrix (ema-compare).
add_library(ema_compare STATIC matrix.cpp report.cpp)
target_link_libraries(ema_compare PUBLIC ema_firmware_sim Threads::Threads PRIVATE ema_warnings)

add_executable(ema-compare main.cpp)
target_link_libraries(ema-compare PRIVATE ema_compare ema_warnings)

if(EMA_BUILD_TESTS)
  add_subdirectory(tests)
endif()
