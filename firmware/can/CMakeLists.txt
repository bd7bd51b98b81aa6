# firmware/can/: the controller wired to the CAN link, the UDP position source and the evdev joystick.

# [can] parsing (firmware/config/can_config.cpp) validates the link with the protocol library and reads
# the position stream's key file with the UDP driver's reader.
target_link_libraries(ema_firmware PUBLIC ema_can_protocol ema_udp)

# ema-controller dispatches to it for hal.kind = "can".
add_library(ema_firmware_can STATIC can_session.cpp link_summary.cpp operator_joystick.cpp position_wiring.cpp
            timing_log.cpp)
target_link_libraries(ema_firmware_can PUBLIC ema_firmware ema_firmware_telemetry ema_can_socket ema_udp ema_rt ema_input PRIVATE ema_service
                      ema_warnings)
if(EMA_HAVE_IGTL)
  target_link_libraries(ema_firmware_can PUBLIC ema_igtl)
endif()

# The SocketCAN settings a configuration implies (bit rates, restart-ms, txqueuelen), and ema-can-link
# that prints them for the boot-time link bring-up.
add_library(ema_can_link_setup STATIC link_setup.cpp)
target_link_libraries(ema_can_link_setup PUBLIC ema_can_protocol PRIVATE ema_warnings)
add_executable(ema-can-link link_setup_main.cpp)
target_link_libraries(ema-can-link PRIVATE ema_can_link_setup ema_firmware ema_warnings)
install(TARGETS ema-can-link RUNTIME DESTINATION bin COMPONENT controller)

if(EMA_BUILD_TESTS)
  ema_add_gtest(firmware_can_link_setup_test SOURCES tests/test_link_setup.cpp LIBS ema_can_link_setup)
endif()
