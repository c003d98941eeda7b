# Tools that are not part of the granshear command (issue 8): the soak program.
#
# Part of the main build (add_subdirectory(tools) in the top-level CMakeLists.txt: built by
# default as build/tools/granshear_soak). For a build of its own it is also a project by itself
# that pulls in ../src:
#   cmake -S tools -B build-soak && cmake --build build-soak -j2 --target granshear_soak
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.25)
  project(granshear_tools VERSION 0.1.0 LANGUAGES C CXX)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  add_compile_options(-Wall -Wextra -Wpedantic)
  execute_process(COMMAND git describe --always --dirty --tags
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} OUTPUT_VARIABLE GRANSHEAR_GIT_DESCRIBE
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT GRANSHEAR_GIT_DESCRIBE)
    set(GRANSHEAR_GIT_DESCRIBE "unknown")
  endif()
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../src ${CMAKE_CURRENT_BINARY_DIR}/granshear-src)
endif()

add_executable(granshear_soak soak.cpp)
target_link_libraries(granshear_soak PRIVATE granshear_simulation)
