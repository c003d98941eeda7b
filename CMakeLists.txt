cmake_minimum_required(VERSION 3.25)
# C is enabled because HDF5's CMake config needs it.
project(granshear VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# ccache where present: rebuilds after a branch switch or in a second worktree cost little.
find_program(GRANSHEAR_CCACHE ccache)
if(GRANSHEAR_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${GRANSHEAR_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${GRANSHEAR_CCACHE})
endif()
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The libFuzzer targets are a project of their own (fuzz/CMakeLists.txt, clang only); this option
# builds just them from the top level (CMakePresets.json "fuzz"). fuzz/build_and_run.sh runs them.
option(GRANSHEAR_FUZZ_ONLY "Build only the libFuzzer targets of fuzz/ (needs clang)" OFF)
if(GRANSHEAR_FUZZ_ONLY)
  add_subdirectory(fuzz)
  return()
endif()

option(GRANSHEAR_NATIVE "Optimise for this machine's CPU (-march=native); not portable" OFF)
option(GRANSHEAR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GRANSHEAR_BUILD_TESTS "Build the test suite" ON)
option(GRANSHEAR_BUILD_BENCH "Build the benchmark programs" ON)

add_compile_options(-Wall -Wextra -Wpedantic)
# CI builds with warnings as errors (.ci/run sets GRANSHEAR_WERROR=1 in the environment).
option(GRANSHEAR_WERROR "Treat compiler warnings as errors" "$ENV{GRANSHEAR_WERROR}")
if(GRANSHEAR_WERROR)
  set(CMAKE_COMPILE_WARNING_AS_ERROR ON)
endif()
if(GRANSHEAR_NATIVE)
  add_compile_options(-march=native)
endif()
if(GRANSHEAR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Debian's python3 (sees python3-* packages)")

# Version string recorded in every output.
execute_process(COMMAND git describe --always --dirty --tags
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE GRANSHEAR_GIT_DESCRIBE
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT GRANSHEAR_GIT_DESCRIBE)
  set(GRANSHEAR_GIT_DESCRIBE "unknown")
endif()

add_subdirectory(src)
add_subdirectory(apps)
add_subdirectory(tools)
if(GRANSHEAR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GRANSHEAR_BUILD_BENCH)
  add_subdirectory(bench)
endif()
add_subdirectory(python)
