# The Python interface (docs/python.md): the compiled module granshear._core and the package
# assembled in <build>/python/granshear (import it with PYTHONPATH=<build>/python), installed by
# `cmake --install` into GRANSHEAR_PYTHON_INSTALL_DIR.
option(GRANSHEAR_BUILD_PYTHON "Build the Python module granshear._core and its tests" ON)
if(NOT GRANSHEAR_BUILD_PYTHON)
  return()
endif()
set(PYBIND11_FINDPYTHON ON)
if(NOT Python_EXECUTABLE)
  set(Python_EXECUTABLE ${Python3_EXECUTABLE})
endif()
find_package(pybind11 2.10 CONFIG REQUIRED)

set(GRANSHEAR_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/granshear)
pybind11_add_module(granshear_python_core MODULE src/core_module.cpp)
set_target_properties(granshear_python_core PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${GRANSHEAR_PYTHON_PACKAGE_DIR})
target_link_libraries(granshear_python_core PRIVATE granshear_simulation)
# A shared module needs position-independent code in the static libraries it links. Their
# functions stay non-interposable (-fno-semantic-interposition: calls and inlining as in the
# PIE build of the executables), and the module exports only its entry point.
foreach(lib granshear_engine granshear_io granshear_observables granshear_theory
        granshear_simulation)
  set_property(TARGET ${lib} PROPERTY POSITION_INDEPENDENT_CODE ON)
  target_compile_options(${lib} PRIVATE -fno-semantic-interposition)
endforeach()
target_link_options(granshear_python_core PRIVATE -Wl,--exclude-libs,ALL)

# The pure-Python files, copied next to the module so that the build tree holds the package.
file(GLOB GRANSHEAR_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/granshear/*.py)
set(GRANSHEAR_PY_COPIES)
foreach(src ${GRANSHEAR_PY_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml)
  get_filename_component(name ${src} NAME)
  if(name STREQUAL "pyproject.toml")
    set(dst ${CMAKE_CURRENT_BINARY_DIR}/${name})
  else()
    set(dst ${GRANSHEAR_PYTHON_PACKAGE_DIR}/${name})
  endif()
  add_custom_command(OUTPUT ${dst} COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${dst}
                     DEPENDS ${src} COMMENT "granshear python: ${name}")
  list(APPEND GRANSHEAR_PY_COPIES ${dst})
endforeach()
add_custom_target(granshear_python ALL DEPENDS ${GRANSHEAR_PY_COPIES} granshear_python_core)
# granshear runs modules of this package (GRANSHEAR_PYTHON_PATH, apps/CMakeLists.txt).
add_dependencies(granshear granshear_python)

# Installation: the package directory for Debian's /usr/bin/python3 under the prefix
# (/usr/local/lib/python3.11/dist-packages is on its sys.path).
set(GRANSHEAR_PYTHON_INSTALL_DIR
    "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install` puts the granshear package (relative to the prefix)")
install(TARGETS granshear_python_core LIBRARY DESTINATION ${GRANSHEAR_PYTHON_INSTALL_DIR}/granshear
        COMPONENT python)
install(FILES ${GRANSHEAR_PY_SOURCES} DESTINATION ${GRANSHEAR_PYTHON_INSTALL_DIR}/granshear
        COMPONENT python)

if(GRANSHEAR_BUILD_TESTS)
  # pytest exits 5 when it collects no test: ctest counts that as a failure.
  add_test(NAME python_api
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_SOURCE_DIR}/tests/python)
  set_tests_properties(python_api PROPERTIES LABELS python TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};GRANSHEAR_EXECUTABLE=$<TARGET_FILE:granshear>;GRANSHEAR_SOURCE_DIR=${CMAKE_SOURCE_DIR};GRANSHEAR_BUILD_DIR=${CMAKE_BINARY_DIR};MPLBACKEND=Agg")
endif()
