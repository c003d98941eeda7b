# Dependencies point one way: apps -> (io, observables, theory) -> engine -> core.
add_library(granshear_version INTERFACE)
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/granshear/version.hpp @ONLY)
target_include_directories(granshear_version INTERFACE ${CMAKE_CURRENT_BINARY_DIR}/generated)

add_library(granshear_core INTERFACE)
target_include_directories(granshear_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(granshear_core INTERFACE granshear_version)

add_subdirectory(engine)
add_subdirectory(observables)
add_subdirectory(io)
add_subdirectory(theory)
add_subdirectory(simulation)
add_subdirectory(analysis)
