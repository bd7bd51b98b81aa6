# Google Benchmark of one control step (run: build/release/control/bench/ema_bench_control).
add_executable(ema_bench_control bench_control_step.cpp)
target_link_libraries(ema_bench_control PRIVATE ema_control benchmark::benchmark benchmark::benchmark_main ema_warnings)
