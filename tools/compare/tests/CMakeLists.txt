# tools/compare/ tests: the headline cell in virtual time, the consistency band, the known-rate reference.
ema_add_gtest(ema_compare_tests SOURCES test_headline.cpp test_tables.cpp LIBS ema_compare)
target_compile_definitions(ema_compare_tests PRIVATE EMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
