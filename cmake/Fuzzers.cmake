# The libFuzzer targets (EMA_BUILD_FUZZERS=ON, clang only), registered in one list that scripts/fuzz.sh
# reads: <build>/fuzzers.tsv, one line a target: name, executable, committed corpus directory, the
# longest input libFuzzer may write [bytes]. docs/fuzzing.md describes the targets and their corpora.
if(EMA_BUILD_FUZZERS AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "EMA_BUILD_FUZZERS needs clang (-fsanitize=fuzzer); configure with CMAKE_CXX_COMPILER=clang++")
endif()

# Coverage feedback, address and undefined-behaviour sanitizers; a UB report ends the run like a crash.
set(EMA_FUZZ_COMPILE_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -g -O1)
set(EMA_FUZZ_LINK_FLAGS -fsanitize=fuzzer,address,undefined)

# ema_add_fuzzer(NAME SOURCES src... CORPUS dir MAX_LEN bytes [LIBS lib...] [DEFINITIONS def...])
# CORPUS is relative to the calling directory; every file in it is a committed seed.
function(ema_add_fuzzer name)
  cmake_parse_arguments(ARG "" "CORPUS;MAX_LEN" "SOURCES;LIBS;DEFINITIONS" ${ARGN})
  if(NOT ARG_CORPUS OR NOT ARG_MAX_LEN)
    message(FATAL_ERROR "ema_add_fuzzer(${name}): CORPUS and MAX_LEN are required")
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE ${ARG_DEFINITIONS})
  target_compile_options(${name} PRIVATE ${EMA_FUZZ_COMPILE_FLAGS})
  target_link_options(${name} PRIVATE ${EMA_FUZZ_LINK_FLAGS})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} ema_warnings)
  set_property(GLOBAL APPEND PROPERTY EMA_FUZZERS
               "${name}\t$<TARGET_FILE:${name}>\t${CMAKE_CURRENT_SOURCE_DIR}/${ARG_CORPUS}\t${ARG_MAX_LEN}")
  set_property(GLOBAL APPEND PROPERTY EMA_FUZZER_TARGETS ${name})
endfunction()

# Called once at the end of the top-level CMakeLists.txt: the list, and ema_fuzzers, which builds them all.
function(ema_write_fuzzer_list)
  get_property(lines GLOBAL PROPERTY EMA_FUZZERS)
  get_property(targets GLOBAL PROPERTY EMA_FUZZER_TARGETS)
  list(JOIN lines "\n" text)
  file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/fuzzers.tsv CONTENT "${text}\n")
  add_custom_target(ema_fuzzers DEPENDS ${targets})
endfunction()
