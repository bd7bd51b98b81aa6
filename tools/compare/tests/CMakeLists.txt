# tools/compare/ tests: the comparison's headline cell in virtual time.
ema_add_gtest(ema_compare_tests SOURCES test_headline.cpp LIBS ema_compare)
target_compile_definitions(ema_compare_tests PRIVATE EMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
