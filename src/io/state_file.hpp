#pragma once
// The file a run starts from (system.init_file, docs/configuration.md): an extended XYZ snapshot
// (io/xyz.hpp) or the last frame of an H5MD trajectory (io/h5md.hpp), told apart by the HDF5
// signature at the start of the file, not by its name.
#include <filesystem>

#include "io/h5md.hpp"
#include "io/xyz.hpp"

namespace granshear::io {

inline XyzFrame read_state_file(const std::filesystem::path& path, int dimension = 3) {
  return is_hdf5_file(path) ? read_h5md_frame(path, dimension) : read_xyz_frame(path, dimension);
}

}  // namespace granshear::io
