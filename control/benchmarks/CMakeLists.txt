# Google Benchmark of one control step (run: build/release/control/benchmarks/ema_benchmark_control).
add_executable(ema_benchmark_control control_step_benchmark.cpp)
target_link_libraries(ema_benchmark_control PRIVATE ema_control benchmark::benchmark benchmark::benchmark_main ema_warnings)
