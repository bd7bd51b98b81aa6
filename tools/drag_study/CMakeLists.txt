# tools/drag_study/: what the drag's vector form changes against the former per-axis form, on a scenario
# (ema-drag-study; docs/physics.md section 1, "Vector drag").
add_executable(ema-drag-study main.cpp)
target_link_libraries(ema-drag-study PRIVATE ema_firmware_sim ema_warnings)
