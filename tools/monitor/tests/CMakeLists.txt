# ema-monitor's tests: the pure parts in GoogleTest, the program itself against real sockets, and the page
# in a real headless Chromium against a real paced simulation.
ema_add_gtest(tools_monitor_test SOURCES test_stream_tracker.cpp test_datagram_json.cpp LIBS ema_monitor
              ema_firmware_telemetry)

# Malformed datagrams of every kind at the running monitor: counted by reason, never a crash.
# A page beyond loopback only with a token (monitor.access).
foreach(case malformed access)
  add_test(NAME monitor.${case}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/malformed_test.py $<TARGET_FILE:ema-monitor> ${case})
  set_tests_properties(monitor.${case} PROPERTIES TIMEOUT 60 LABELS monitor)
endforeach()

# The page in headless Chromium (python3-selenium, chromium-driver) against ema-controller --realtime:
# about 20 s. The screenshot and the plot of the same run are left in artefacts/.
add_test(NAME monitor.browser
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.py $<TARGET_FILE:ema-controller>
                 $<TARGET_FILE:ema-monitor> ${PROJECT_SOURCE_DIR}/config ${PROJECT_SOURCE_DIR}/scripts/plot_run.py
                 ${CMAKE_CURRENT_BINARY_DIR}/artefacts)
set_tests_properties(monitor.browser PROPERTIES TIMEOUT 180 LABELS monitor)

# A reader that stops reading: the loop's timing beside a run without a reader (a printed ratio, not
# asserted: the machine is shared), and the drops counted on both ends (asserted). About 15 s.
add_test(NAME monitor.stalled_reader
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/stalled_reader_test.py $<TARGET_FILE:ema-controller>
                 ${PROJECT_SOURCE_DIR}/config ${CMAKE_CURRENT_BINARY_DIR}/artefacts)
set_tests_properties(monitor.stalled_reader PROPERTIES TIMEOUT 120 LABELS monitor)
