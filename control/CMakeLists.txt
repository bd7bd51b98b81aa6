# control/: plant model, GLC, PI with bias, tuning, saturation, reference shaping, estimation, allocation.
# Depends on Eigen and the standard library only: no OS headers, no I/O, no heap after initialisation.
add_library(ema_control STATIC
  allocation.cpp
  authority.cpp
  reference_shaper.cpp
  tuning.cpp
)
target_include_directories(ema_control PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ema_control PUBLIC Eigen3::Eigen PRIVATE ema_warnings)
# Lets tests forbid Eigen heap allocation at run time (Eigen::internal::set_is_malloc_allowed); defined for
# every user of the library so all translation units agree. The check costs nothing on the allocation-free path.
target_compile_definitions(ema_control PUBLIC EIGEN_RUNTIME_NO_MALLOC)

add_subdirectory(estimation)

if(EMA_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(EMA_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
