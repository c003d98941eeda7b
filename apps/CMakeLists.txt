find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
# One source file per subcommand (cmd_*.cpp); main.cpp wires them together. The sweep command's
# parts (the sweep file, the plan, the sweep directory, snakemake, the aggregate) are sweep_*.cpp.
file(GLOB GRANSHEAR_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
file(GLOB GRANSHEAR_SWEEP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sweep_*.cpp)
add_executable(granshear main.cpp child_process.cpp python_runner.cpp ${GRANSHEAR_COMMAND_SOURCES}
               ${GRANSHEAR_SWEEP_SOURCES})
target_include_directories(granshear PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(granshear PRIVATE granshear_analysis granshear_simulation granshear_io granshear_observables granshear_theory
                      granshear_engine CLI11::CLI11 fmt::fmt)
# Where the Python package's sources live (GRANSHEAR_PYTHON_DIR: scripts and the workflow are
# found from it) and the PYTHONPATH of the Python modules granshear runs: the build tree's package
# first, which also holds the compiled granshear._core the sweep aggregate's theory needs
# (python/CMakeLists.txt), then the sources (a build without the Python module).
target_compile_definitions(granshear PRIVATE
  GRANSHEAR_PYTHON_DIR="${CMAKE_SOURCE_DIR}/python"
  GRANSHEAR_PYTHON_PATH="${CMAKE_BINARY_DIR}/python:${CMAKE_SOURCE_DIR}/python"
  GRANSHEAR_PYTHON_EXECUTABLE="${Python3_EXECUTABLE}")
