# Tests of the OpenIGTLink source: the decoder, the source on loopback sockets, and the source against
# Debian's example programs, which this build compiles from their sources in openigtlink-examples.
ema_add_gtest(drivers_igtl_test SOURCES test_igtl_decoder.cpp test_igtl_loopback.cpp test_fuzz_corpus.cpp LIBS ema_igtl)
# The fuzzer's committed seeds (drivers/igtl/fuzz/make_corpus.cpp) decode as valid (test_fuzz_corpus.cpp).
target_compile_definitions(drivers_igtl_test PRIVATE EMA_IGTL_CORPUS_DIR="${PROJECT_SOURCE_DIR}/drivers/igtl/fuzz/corpus")
# Its own executable: the counting operator new replaces the global one for the whole program.
ema_add_gtest(drivers_igtl_no_allocation_test SOURCES test_igtl_no_allocation.cpp LIBS ema_igtl)

# The example tracker client (TRANSFORM at a given rate) and tracking-data server (TDATA on STT_TDATA),
# built from /usr/share/doc/openigtlink-examples as shipped: third-party code, without our warnings.
set(EMA_IGTL_EXAMPLES_DIR /usr/share/doc/openigtlink-examples/examples CACHE PATH
    "sources of Debian's openigtlink-examples")
if(NOT EXISTS ${EMA_IGTL_EXAMPLES_DIR}/Tracker/TrackerClient.cxx)
  message(FATAL_ERROR "${EMA_IGTL_EXAMPLES_DIR}/Tracker/TrackerClient.cxx not found: install openigtlink-examples "
                      "(scripts/install-deps.sh)")
endif()
foreach(example Tracker/TrackerClient TrackingData/TrackingDataServer)
  get_filename_component(name ${example} NAME)
  add_executable(igtl_example_${name} ${EMA_IGTL_EXAMPLES_DIR}/${example}.cxx)
  target_include_directories(igtl_example_${name} SYSTEM PRIVATE ${OpenIGTLink_INCLUDE_DIRS})
  target_compile_options(igtl_example_${name} PRIVATE -w)
  target_link_libraries(igtl_example_${name} PRIVATE OpenIGTLink)
endforeach()
ema_add_gtest(drivers_igtl_examples_test SOURCES test_igtl_examples.cpp LIBS ema_igtl)
add_dependencies(drivers_igtl_examples_test igtl_example_TrackerClient igtl_example_TrackingDataServer)
target_compile_definitions(drivers_igtl_examples_test PRIVATE
  EMA_IGTL_TRACKER_CLIENT="$<TARGET_FILE:igtl_example_TrackerClient>"
  EMA_IGTL_TRACKING_DATA_SERVER="$<TARGET_FILE:igtl_example_TrackingDataServer>")
