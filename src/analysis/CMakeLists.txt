# The analyses of run directories: the stability verdict of a run (run_analysis) and the mode
# analysis of `granshear modes` (mode_analysis*.cpp, one step each; mode_analysis_internal.hpp).
find_package(fmt REQUIRED)
add_library(granshear_analysis STATIC
  run_analysis.cpp
  mode_analysis.cpp
  mode_analysis_series.cpp
  mode_analysis_window.cpp
  mode_analysis_correlation.cpp
  mode_analysis_fit.cpp
  mode_analysis_growth.cpp
  mode_analysis_json.cpp)
target_link_libraries(granshear_analysis PUBLIC granshear_simulation PRIVATE fmt::fmt)
