find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
add_library(granshear_simulation STATIC sampler.cpp simulation.cpp summary.cpp progress.cpp
            run_lock.cpp
            stop_signal.cpp collapse_detector.cpp state_check.cpp engine_checkpoint.cpp)
target_link_libraries(granshear_simulation PUBLIC granshear_io granshear_observables
                      granshear_theory granshear_engine nlohmann_json::nlohmann_json
                      PRIVATE fmt::fmt)
