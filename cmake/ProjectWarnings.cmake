# Warning flags for the project's own targets. Third-party headers (Eigen, toml++) come in as SYSTEM
# includes through their imported targets, so their warnings do not fail the build.
add_library(ema_warnings INTERFACE)
target_compile_options(ema_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual -Wcast-align
  -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough -Wmissing-declarations)
# GCC 12 reports -Wrestrict inside libstdc++'s std::string concatenation at -O2 (GCC bug 105329), a false
# positive in the library's inline code, not in ours.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12
   AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(ema_warnings INTERFACE -Wno-restrict)
endif()
if(EMA_WERROR)
  target_compile_options(ema_warnings INTERFACE -Werror)
endif()

# Each GoogleTest case's time limit [s]; a sanitized Debug build runs several times slower (the asan preset
# sets 900).
set(EMA_GTEST_TIMEOUT_S 300 CACHE STRING "time limit of each GoogleTest case [s]")

# ema_add_gtest(NAME SOURCES... LIBS...) builds one GoogleTest program and registers its tests.
function(ema_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main ema_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${EMA_GTEST_TIMEOUT_S})
endfunction()
