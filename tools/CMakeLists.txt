# tools/: programs for the people around the controller that do not run on the board (ema-monitor may: it only reads).
add_subdirectory(compare)
add_subdirectory(drag_study)
add_subdirectory(vcan-run)
add_subdirectory(monitor)
add_subdirectory(emactl)
add_subdirectory(soak)
