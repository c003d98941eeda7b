# libFuzzer targets for the readers of user files (issue 8). A project of its own, built with
# clang (Debian's clang-14 + libclang-rt-14-dev) in a separate build directory:
#
#   CC=clang-14 CXX=clang++-14 cmake -S fuzz -B build-fuzz && cmake --build build-fuzz -j2
#
# or simply fuzz/build_and_run.sh (builds, makes the seed corpora and runs the fuzzers).
# The granshear_io sources the readers need are compiled here with the fuzzer and sanitizer
# instrumentation; nothing of the main build is reused.
cmake_minimum_required(VERSION 3.25)
project(granshear_fuzz VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "libFuzzer needs clang: CC=clang-14 CXX=clang++-14 cmake -S fuzz -B build-fuzz")
endif()

set(GRANSHEAR_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/..)
set(SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)

set(GRANSHEAR_GIT_DESCRIBE fuzz)
set(PROJECT_VERSION 0.1.0)
configure_file(${GRANSHEAR_ROOT}/src/version.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/granshear/version.hpp @ONLY)

# The readers and what they call, instrumented for coverage (fuzzer-no-link) and sanitizers.
add_library(fuzz_io STATIC
  ${GRANSHEAR_ROOT}/src/io/atomic_file.cpp
  ${GRANSHEAR_ROOT}/src/io/checkpoint_file.cpp
  ${GRANSHEAR_ROOT}/src/io/config.cpp
  ${GRANSHEAR_ROOT}/src/io/h5md.cpp
  ${GRANSHEAR_ROOT}/src/io/xyz.cpp)
target_include_directories(fuzz_io PUBLIC ${GRANSHEAR_ROOT}/src
                           ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_options(fuzz_io PUBLIC ${SANITIZE} PRIVATE -fsanitize=fuzzer-no-link)
target_link_options(fuzz_io PUBLIC ${SANITIZE})
target_link_libraries(fuzz_io PUBLIC tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
                      HDF5::HDF5)

foreach(target fuzz_config fuzz_checkpoint fuzz_xyz)
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${target} PRIVATE fuzz_io)
endforeach()

# Writes seed inputs (a checkpoint laid out as the run driver writes one, XYZ states).
add_executable(make_seeds make_seeds.cpp)
target_link_libraries(make_seeds PRIVATE fuzz_io)
