# Kinetic theory: Enskog coefficients, uniform shear, linear stability, propagator (issue 4, 9).
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Boost REQUIRED)
find_package(nlohmann_json REQUIRED)

add_library(granshear_theory STATIC
  enskog.cpp
  uniform_shear.cpp
  linear_operator.cpp
  spectrum.cpp
  stability.cpp
  propagator.cpp
  report.cpp)
# nlohmann_json is PUBLIC: theory/report.hpp returns nlohmann::json to the command.
target_link_libraries(granshear_theory
  PUBLIC granshear_core Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE Boost::headers)
