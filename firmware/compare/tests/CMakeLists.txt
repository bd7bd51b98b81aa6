# firmware/compare/ tests: the PID baseline's design, its cap and anti-windup, its allocation-free step,
# the [control] law selection, and the comparison's headline cell in virtual time.
ema_add_gtest(ema_compare_tests
  SOURCES test_pid_gains.cpp test_pid_limits.cpp test_pid_no_alloc.cpp test_law_config.cpp test_headline.cpp
  LIBS ema_compare)
target_compile_definitions(ema_compare_tests PRIVATE EMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
