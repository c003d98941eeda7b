# Observables: temperatures, pressure, Fourier modes, profiles, statistics of time series and the
# stability verdict. Depends only on core (Snapshot, Vec3, Sym3); Eigen for the small dense solves.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)

add_library(granshear_observables STATIC
  blocking.cpp
  decay_fit.cpp
  fourier_modes.cpp
  local_temperature.cpp
  mode_growth.cpp
  order_parameter.cpp
  pressure.cpp
  profiles.cpp
  running_stats.cpp
  sine_fit.cpp
  temperature.cpp
  time_correlation.cpp
  verdict.cpp)
target_link_libraries(granshear_observables PUBLIC granshear_core PRIVATE Eigen3::Eigen fmt::fmt)
