# sim_hal/: simulated implementations of hal/ backed by the plant model.
add_library(ema_sim_hal STATIC
  sim_plant.cpp
  sim_position_sensor.cpp
)
target_link_libraries(ema_sim_hal PUBLIC ema_hal ema_control PRIVATE ema_warnings)
