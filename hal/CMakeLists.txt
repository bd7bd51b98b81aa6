# hal/: the interfaces the loop talks to. Header-only; depends only on control/ value types.
add_library(ema_hal INTERFACE)
target_include_directories(ema_hal INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(ema_hal INTERFACE Eigen3::Eigen)
