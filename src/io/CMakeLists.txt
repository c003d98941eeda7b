# granshear_io: file formats (configuration, snapshots, trajectories, time series, checkpoints).
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)

add_library(granshear_io STATIC
  atomic_file.cpp
  checkpoint_file.cpp
  config.cpp
  csv.cpp
  h5md.cpp
  json.cpp
  xyz.cpp)
target_link_libraries(granshear_io
  PUBLIC granshear_core tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
  PRIVATE HDF5::HDF5)
