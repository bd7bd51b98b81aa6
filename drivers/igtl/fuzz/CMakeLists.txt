# libFuzzer target for the OpenIGTLink decoder (EMA_BUILD_FUZZERS=ON, cmake/Fuzzers.cmake; scripts/fuzz.sh
# runs it), seeded with corpus/: valid messages of each type (make_corpus.cpp). A TDATA of 4 elements is
# 58 + 280 bytes; 1024 leaves room for larger ones.
ema_add_fuzzer(fuzz_igtl_decoder SOURCES fuzz_igtl_decoder.cpp ../igtl_decoder.cpp CORPUS corpus MAX_LEN 1024
               LIBS OpenIGTLink Eigen3::Eigen)
target_include_directories(fuzz_igtl_decoder SYSTEM PRIVATE ${OpenIGTLink_INCLUDE_DIRS})
