# control/estimation/: state estimators (velocity, blood flow) implementing control/state_estimator.hpp.
target_sources(ema_control PRIVATE
  axis_ekf.cpp
  ekf_state_estimator.cpp
  estimator_config.cpp
  health_limits.cpp
)

if(EMA_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(EMA_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
