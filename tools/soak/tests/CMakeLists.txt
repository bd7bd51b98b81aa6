# tools/soak/ tests: the checker and the CSV check fail by name on broken input; the whole soak fails on a
# system that hides a fault; the short form of the soak (docs/soak.md).
ema_add_gtest(ema_soak_tests SOURCES test_cycle_checker.cpp test_csv_check.cpp test_soak_fails.cpp LIBS ema_soak)
target_compile_definitions(ema_soak_tests PRIVATE EMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

# The short form: three segments, every fault kind three times, on the one-axis joystick scenario and the
# two-axis waypoints one in turn (the long form, scripts/soak.sh, plays every feasible scenario); the
# memory reference after the second, once both have run: about 75 s of a 2-core machine in the debug
# build, longer under ASan (scripts/sanitize.sh). Not under qemu in a cross build: it is a host figure.
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME soak.short
           COMMAND ema-soak --hours 0.06 --seed 1 --csv-dir ${CMAKE_CURRENT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR}/config/feasible_eq29_1d.toml ${PROJECT_SOURCE_DIR}/config/feasible_waypoints_2d.toml)
  set_tests_properties(soak.short PROPERTIES TIMEOUT 600 LABELS soak)
endif()
