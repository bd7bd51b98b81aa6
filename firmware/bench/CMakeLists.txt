# Google Benchmark of the simulation speed (run: build/release/firmware/bench/ema_bench_sim).
add_executable(ema_bench_sim bench_sim_speed.cpp)
target_link_libraries(ema_bench_sim PRIVATE ema_firmware benchmark::benchmark benchmark::benchmark_main ema_warnings)
target_compile_definitions(ema_bench_sim PRIVATE EMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
