# tools/emactl/ unit tests: the fit, the step response, the wiring diagnosis, the bus view, in process.
ema_add_gtest(emactl_test SOURCES test_actuation_fit.cpp test_step_response.cpp test_wiring.cpp test_bus_view.cpp
              LIBS ema_emactl)

# The command line without a bus: help, usage errors, refusals, a missing interface, calibrate --probe.
# The script runs the program itself, not through qemu-user: the host build only (README.md, Cross builds).
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME tools.emactl_cli
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/emactl_cli_test.py $<TARGET_FILE:emactl>
                   ${PROJECT_SOURCE_DIR}/config/hil_commissioning_3d.toml ${CMAKE_CURRENT_BINARY_DIR}/cli)
endif()
