find_package(GTest REQUIRED)
include(GoogleTest)

# Every tests/unit/*_test.cpp and tests/physics/*_test.cpp is its own executable; each TEST
# becomes a ctest entry labelled "unit" or "physics" (run apart with ctest -L).
function(granshear_add_tests dir label timeout)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cpp)
  foreach(src ${sources})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    # Link only the module a test is about (by file-name prefix), so modules build apart.
    if(name MATCHES "^theory_")
      set(libs granshear_theory)
    elseif(name MATCHES "^io_")
      set(libs granshear_io)
    elseif(name MATCHES "^observables_")
      set(libs granshear_observables)
    else()
      set(libs granshear_analysis granshear_simulation granshear_io granshear_observables
               granshear_theory granshear_engine)
    endif()
    target_link_libraries(${name} PRIVATE ${libs} GTest::gtest GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE
      GRANSHEAR_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      GRANSHEAR_BINARY_DIR="${CMAKE_BINARY_DIR}"
      GRANSHEAR_PYTHON_EXECUTABLE="${Python3_EXECUTABLE}")
    gtest_discover_tests(${name} PROPERTIES LABELS ${label} TIMEOUT ${timeout}
                         DISCOVERY_TIMEOUT 60)
    add_dependencies(${label}_tests ${name})
  endforeach()
endfunction()

# One target per label (unit_tests, physics_tests) that builds all its executables: CMake's
# top-level Makefile is .NOTPARALLEL, so `cmake --build --target a b c` would build the
# one-file test programs one after the other on a single core (scripts/test-sanitizers.sh).
add_custom_target(unit_tests)
add_custom_target(physics_tests)

granshear_add_tests(unit unit 300)
granshear_add_tests(physics physics 1800)

# Script-level tests (command line, Python readers) live in tests/cli.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt)
  add_subdirectory(cli)
endif()
