# tools/: programs for the people around the controller that do not run on the board.
add_subdirectory(compare)
add_subdirectory(vcan-run)
add_subdirectory(emactl)
