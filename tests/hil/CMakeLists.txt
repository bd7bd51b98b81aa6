# tests/hil/: host-in-the-loop tests over a real vcan (natively, or inside User-Mode Linux).
add_test(NAME hil.vcan_smoke COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/vcan_smoke_test.sh)
set_tests_properties(hil.vcan_smoke PROPERTIES TIMEOUT 300)
