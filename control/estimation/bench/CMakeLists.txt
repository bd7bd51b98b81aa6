# Benchmark of the estimator's per-cycle cost.
add_executable(ema_bench_estimator bench_estimator.cpp)
target_link_libraries(ema_bench_estimator PRIVATE ema_control benchmark::benchmark ema_warnings)
