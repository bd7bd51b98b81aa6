# Benchmark of the estimator's per-cycle cost.
add_executable(ema_benchmark_estimator estimator_benchmark.cpp)
target_link_libraries(ema_benchmark_estimator PRIVATE ema_control benchmark::benchmark ema_warnings)
