# Unit tests of the state estimator.
ema_add_gtest(ema_estimation_tests
  SOURCES
    test_estimator_config.cpp
    test_estimator_convergence.cpp
    test_estimator_flow_step.cpp
    test_estimator_heart_rate.cpp
    test_estimator_vector_drag.cpp
    test_estimator_consistency.cpp
    test_estimator_health.cpp
    test_estimator_accuracy.cpp
    test_health_limits.cpp
  LIBS ema_control)

# The allocation test replaces the global operator new and builds the estimator sources itself with
# EIGEN_RUNTIME_NO_MALLOC, so that Eigen's own allocation check is compiled into the code under test.
ema_add_gtest(ema_estimation_noalloc_tests
  SOURCES
    test_estimator_no_alloc.cpp
    ../axis_ekf.cpp
    ../ekf_state_estimator.cpp
    ../estimator_config.cpp
  LIBS Eigen3::Eigen)
target_include_directories(ema_estimation_noalloc_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(ema_estimation_noalloc_tests PRIVATE EIGEN_RUNTIME_NO_MALLOC)
