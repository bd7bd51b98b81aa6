# tests/: cross-module, closed-loop and host-in-the-loop tests.
#
# A cross build (presets aarch64, armhf) runs its tests on this machine under qemu-user and registers only
# what can run there (README.md, Cross builds): the unit, closed-loop, configuration and verdict tests. A
# test that starts a program starts it through CMAKE_CROSSCOMPILING_EMULATOR (empty on the host), since a
# target program cannot be executed directly on the build machine.
ema_add_gtest(ema_closed_loop_tests
  SOURCES closed_loop/test_exact_linearization.cpp closed_loop/test_tracking.cpp
          closed_loop/test_scenarios.cpp closed_loop/test_tuning_refusal.cpp closed_loop/test_anti_windup.cpp
          closed_loop/test_faults.cpp closed_loop/test_loop_no_alloc.cpp closed_loop/test_overrun.cpp
          closed_loop/test_fault_keys.cpp closed_loop/test_loop_events.cpp closed_loop/test_vector_drag_loop.cpp
          closed_loop/test_heart_rate_loop.cpp closed_loop/test_heart_rate_keys.cpp
          closed_loop/test_fault_windows.cpp closed_loop/test_flow_step_loop.cpp
          closed_loop/test_integration_step.cpp
  LIBS ema_firmware_sim ema_rt)
target_compile_definitions(ema_closed_loop_tests PRIVATE EMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
target_include_directories(ema_closed_loop_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

ema_add_gtest(ema_config_tests
  SOURCES config/test_config_errors.cpp config/test_settings_table.cpp config/test_preflight.cpp
          config/test_preflight_claims.cpp
  LIBS ema_bench_sim)
# EMA_CONTROLLER_COMMAND: the words that start ema-controller, as string literals (the emulator's, then
# the executable's path).
set(controller_command "")
foreach(word IN LISTS CMAKE_CROSSCOMPILING_EMULATOR ITEMS "$<TARGET_FILE:ema-controller>")
  string(APPEND controller_command "\"${word}\",")
endforeach()
target_compile_definitions(ema_config_tests PRIVATE EMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
                           EMA_CONTROLLER_COMMAND=${controller_command})
add_dependencies(ema_config_tests ema-controller)

# Every verdict of the simulated HAL with its exit status, usage errors, and SIGINT/SIGTERM mid-run
# (tests/verdicts/verdicts_test.py); in a cross build ema-controller runs under --emulator.
set(emulator_options "")
foreach(word IN LISTS CMAKE_CROSSCOMPILING_EMULATOR)
  list(APPEND emulator_options --emulator ${word})
endforeach()
foreach(case verdicts usage interrupted)
  add_test(NAME verdicts.${case}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/verdicts/verdicts_test.py ${emulator_options}
                   $<TARGET_FILE:ema-controller> ${PROJECT_SOURCE_DIR}/config ${case})
endforeach()

# The rest checks the build machine's side (vcan, User-Mode Linux, libFuzzer, python-can, the sources and
# documents) and is the same in every build: the host build runs it.
if(CMAKE_CROSSCOMPILING)
  return()
endif()

add_subdirectory(hil)
add_subdirectory(packaging)

# ema-controller --events: the table, and a missing, foreign, corrupt or other-version file refused by name.
add_test(NAME event_log.cli
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/event_log/events_cli_test.py
                 $<TARGET_FILE:ema-controller> ${PROJECT_SOURCE_DIR}/config)

# The event log and the CSV run log after SIGKILL at seeded random instants of a virtual-time run: whole,
# consistent, a prefix of an un-killed run's (tests/event_log/crash_test.py; --repeats 100 is the long form).
add_test(NAME event_log.crash
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/event_log/crash_test.py $<TARGET_FILE:ema-controller>
                 ${PROJECT_SOURCE_DIR}/config --repeats 20)
# The CSV reader it checks is the HIL checkers', which load the build's fault bits (tests/hil/CMakeLists.txt).
set_tests_properties(event_log.crash PROPERTIES TIMEOUT 300
                     ENVIRONMENT "HIL_FAULT_BITS=${CMAKE_CURRENT_BINARY_DIR}/hil/fault_bits.json")

# Every libFuzzer target (scripts/fuzz.sh, one clang build directory): each committed corpus input once,
# then 4 s of random run per target (docs/fuzzing.md).
add_test(NAME fuzz.all COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh --build-dir ${CMAKE_BINARY_DIR}/fuzz 4)
set_tests_properties(fuzz.all PROPERTIES TIMEOUT 1200)

# The README's key table is the one the settings tables generate (scripts/readme-settings.sh).
add_test(NAME docs.readme_settings_table
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/readme-settings.sh $<TARGET_FILE:ema-controller>
                 $<TARGET_FILE:ema-bench-sim>)

# Every file path cited in the code, the scripts and the documents exists in the repository.
add_test(NAME docs.cited_paths_exist COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/doc_paths_test.py
         ${PROJECT_SOURCE_DIR})

# --check-config says valid exactly when a one-second run arms and does not fault, over the shipped
# scenarios and mutations of them (tests/verdicts/preflight_property_test.py).
add_test(NAME verdicts.preflight_property
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/verdicts/preflight_property_test.py
                 $<TARGET_FILE:ema-controller> ${PROJECT_SOURCE_DIR}/config)

# The loop over OpenIGTLink against the UDP datagram path, in process, both on real loopback sockets.
if(EMA_HAVE_IGTL)
ema_add_gtest(ema_position_transport_tests SOURCES closed_loop/test_position_transport.cpp
              LIBS ema_firmware_sim ema_igtl ema_udp)
target_compile_definitions(ema_position_transport_tests PRIVATE EMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
target_include_directories(ema_position_transport_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop)
endif()
