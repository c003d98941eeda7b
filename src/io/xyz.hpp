#pragma once
// Extended XYZ snapshots, readable by OVITO, ASE and by eye.
//
//   line 1: N
//   line 2: Lattice="L 0 0 offset L 0 0 0 L" Origin="ox oy oz"
//           Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1 Time=t Collisions=c
//           ShearRate=a LeesEdwardsOffset=offset pbc="T T T" [extra key=value ...]
//   N lines: species x y z vx vy vz radius
// (rough spheres: then omega:R:3; mixtures: each grain's radius, then masses:R:1 and, for
// species, species_index:I:1, with the species column the chemical symbol of atomic number
// index + 1, so that ASE reads the file)
//
// Lattice lists the three cell vectors a1 a2 a3 (ASE and OVITO both read it that way). The
// Lees-Edwards offset is the x component of a2: the images above the cell are shifted by it, which
// is exactly the periodicity of a sheared (triclinic) cell, so "wrap at periodic boundaries" and
// neighbour analysis in OVITO respect the sliding boundary. Origin places that cell centred on 0
// (positions are in [-L/2, L/2)^3). Velocities are lab-frame. Numbers have 17 significant digits,
// so reading a file back gives the identical doubles.
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/snapshot.hpp"
#include "io/error.hpp"

namespace granshear::io {

class XyzError : public Error {
 public:
  using Error::Error;
};

// Extra comment-line entries, written in order after the standard keys. Keys must match
// [A-Za-z_][A-Za-z0-9_-]* and not be one of the standard keys; values are quoted when needed.
using XyzInfo = std::vector<std::pair<std::string, std::string>>;

struct XyzOptions {
  // Species name of every grain. ASE needs a chemical symbol; OVITO takes any name.
  std::string species = "Ar";
  double radius = 0.5;  // sigma / 2
  // 2: hard disks (docs/two-dimensions.md): pbc="T T F", so that ASE and OVITO take the
  // snapshot as a 2-D cell periodic in x and y (z = 0 for every disk; a3 stays (0, 0, L)).
  int dimension = 3;
};

// The file text.
std::string format_xyz(const Snapshot& s, const XyzInfo& extra = {}, const XyzOptions& opt = {});
// Write atomically (temporary, fsync, rename).
void write_xyz(const std::filesystem::path& path, const Snapshot& s, const XyzInfo& extra = {},
               const XyzOptions& opt = {});
// The same file from a snapshot of `count` grains given in pieces (no whole snapshot held).
void write_xyz(const std::filesystem::path& path, std::size_t count, const SnapshotPieces& each,
               const XyzInfo& extra = {}, const XyzOptions& opt = {});

struct XyzFrame {
  Snapshot snapshot;
  // Every key=value of the comment line, in order, quotes removed.
  std::vector<std::pair<std::string, std::string>> info;
  std::vector<std::string> species;
  std::vector<double> radius;  // empty when the file has no radius column
  // Mixtures (docs/mixtures.md): the masses:R:1 (or mass:R:1) and species_index:I:1 columns,
  // empty when the file has none.
  std::vector<double> mass;
  std::vector<std::int32_t> species_index;

  // Value of a comment-line key, or nullptr.
  const std::string* find(std::string_view key) const;
};

// Read the first frame of an extended XYZ file: ours, or another program's with pos and velo
// (also accepted: velocities, vel, momenta (mass 1); image:I:3 if present). The cell must be a
// cube of side L, optionally sheared along x by y (a2 = (offset, L, 0)). Files whose cell is
// not centred on 0 (no Origin, as ASE writes them) are shifted to the centred convention and
// grains outside the primary cell are wrapped with the Lees-Edwards rule. Errors are XyzError
// messages "xyz <file>:<line>: <problem>".
// dimension 2 (hard disks, docs/two-dimensions.md): pbc may be "T T F", the cell's z is not
// shifted, and every grain must have z = 0 and v_z = 0 (as granshear's 2-D snapshots have).
XyzFrame read_xyz_frame(const std::filesystem::path& path, int dimension = 3);
XyzFrame parse_xyz_frame(std::string_view text, std::string_view source, int dimension = 3);
Snapshot read_xyz(const std::filesystem::path& path);

}  // namespace granshear::io
