# firmware/service/: the systemd notification protocol (READY, STATUS, WATCHDOG, STOPPING) through
# libsystemd's sd_notify, fed by a thread of its own from what the loop publishes in atomics.
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
add_library(ema_service STATIC service_notifier.cpp)
target_link_libraries(ema_service PUBLIC ema_firmware Threads::Threads PRIVATE PkgConfig::LIBSYSTEMD ema_warnings)

if(EMA_BUILD_TESTS)
  ema_add_gtest(firmware_service_notifier_test SOURCES tests/test_service_notifier.cpp LIBS ema_service)
endif()
