# firmware/event_log/: the crash-safe event log (docs/event-log.md): SQLite through its C API, written by a
# thread of its own from a lock-free ring the loop pushes into; its table for ema-controller --events.
add_library(ema_event_log STATIC event_log.cpp event_recorder.cpp event_table.cpp)
target_link_libraries(ema_event_log PUBLIC ema_firmware ema_rt PkgConfig::SQLITE3 PRIVATE PkgConfig::SODIUM ema_warnings)

if(EMA_BUILD_TESTS)
  ema_add_gtest(firmware_event_log_test SOURCES tests/test_event_log.cpp LIBS ema_event_log)
endif()
