# Google Benchmark of the simulation speed (run: build/release/firmware/benchmarks/ema_benchmark_sim).
add_executable(ema_benchmark_sim sim_speed_benchmark.cpp)
target_link_libraries(ema_benchmark_sim PRIVATE ema_firmware_sim benchmark::benchmark benchmark::benchmark_main ema_warnings)
target_compile_definitions(ema_benchmark_sim PRIVATE EMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
