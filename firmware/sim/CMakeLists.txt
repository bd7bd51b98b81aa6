# firmware/sim/: the loop wired to the simulated HAL (sim_hal/), and the scenario's [sim] section. Not
# board code: ema-controller, the emulated bench, the comparison and the tests compose it.
add_library(ema_firmware_sim STATIC paced_run.cpp scenario.cpp sim_session.cpp)
target_link_libraries(ema_firmware_sim PUBLIC ema_firmware ema_firmware_telemetry ema_rt ema_sim_hal PRIVATE ema_warnings)
