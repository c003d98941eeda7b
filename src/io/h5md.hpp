#pragma once
// H5MD 1.1 trajectory writer (HDF5 C API behind a pimpl; no HDF5 header leaks to users).
//
// Layout (step = collision count, int64; time = simulation time, float64):
//   /h5md                          version = [1, 1]
//     author/                      name (a person: H5mdMetadata::author)
//     modules/units/               version = [1, 0], system = "reduced" (H5MD units module):
//                                  value and time datasets carry a `unit` attribute in sigma,
//                                  m, E (energy, k_B = 1) and tau = sigma sqrt(m / E)
//     creator/                     name = "granshear", version = "<kVersion> (<git describe>)"
//   /particles/all
//     position/{step, time, value [frame][N][3] float64}
//     velocity/{step, time, value [frame][N][3] float64}      lab frame
//     image/{step, time, value [frame][N][3] int32}
//     species  [N] int32 (all 0)          radius [N] float64 (sigma / 2)
//     mixtures (H5mdMetadata::diameter given, docs/mixtures.md): species [N] the species labels
//     (0 where a grain has none), radius [N] each grain's d_i / 2, and also
//     mass [N] float64 and diameter [N] float64 (time-independent per-particle data, as H5MD
//     allows: a dataset in place of a time series)
//     box/                          dimension = 3, boundary = ["periodic"] * 3
//       edges/{step, time, value [frame][3][3] float64}  rows a1 = (L,0,0), a2 = (offset,L,0),
//                                                          a3 = (0,0,L): a sheared cell
//     lees_edwards/                 as ESPResSo writes it (/particles/<group>/lees_edwards)
//       offset/{step, time, value [frame][1] float64}    Lees-Edwards offset in [0, L)
//       direction/{step, time, value [frame][1] int32}   shear (flow) direction, 0 = x
//       normal/{step, time, value [frame][1] int32}      shear-plane normal, 1 = y
//       shear_rate/{step, time, value [frame][1] float64} shear rate a in force at the frame
//     stage/{step, time, value [frame] int32}         index of the configuration's stage
//     alpha/{step, time, value [frame] float64}       that stage's coefficient of restitution
//   /observables/<name>/{step, time, value [sample] or [sample][dim] float64}
//   In 2-D (H5mdMetadata::dimension = 2, hard disks): position, velocity and image are
//   [frame][N][2] (the z lanes, exactly 0, are dropped), box has dimension = 2 and boundary =
//   ["periodic"] * 2, edges are [frame][2][2] with rows (L, 0), (offset, L); no angular velocity.
//   /parameters                    attributes config (the effective TOML), seed, and any extras
//
// Every frame element shares position/step and position/time through HDF5 hard links (H5MD
// allows this for data sampled together); observables have their own step and time.
// Datasets are chunked and extensible; object time stamps are off, so two identical runs give
// files with identical content.
//
// Crash safety and resume: the file is flushed when created, and flush() (or sync()) must be
// called before each checkpoint is written, so the file on disk always holds at least what
// the checkpoint expects; the checkpoint stores counts().serialize(). A resumed run calls
// resume(path, N, counts): it rebuilds the file from the entries the checkpoint knows about
// and drops everything written after it, so that appending produces the same content as a run
// that was never interrupted. (HDF5 1.10 has no journal: a SIGKILL in the middle of an HDF5
// write can leave the file's metadata inconsistent for further writing, which is why resume()
// copies instead of appending in place; the fault test io_h5md_kill_test exercises this.)
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/snapshot.hpp"
#include "io/error.hpp"
#include "io/xyz.hpp"

namespace granshear::io {

class H5mdError : public Error {
 public:
  using Error::Error;
};

// What a frame records besides the snapshot (the shear rate is Snapshot::shear_rate).
struct H5mdFrameInfo {
  std::int32_t stage = 0;
  double alpha = 1.0;
};

// The H5MD author (a person): `configured` if not empty (the configuration's [meta] author),
// else $GRANSHEAR_AUTHOR, else the login name of the user (password database, then $USER,
// $LOGNAME), else "unknown".
std::string h5md_author(const std::string& configured = "");

struct H5mdMetadata {
  std::string author = "unknown";  // /h5md/author name (a person, per H5MD)
  std::string config_toml;         // /parameters attribute "config"
  std::uint64_t seed = 0;          // /parameters attribute "seed"
  // More string attributes of /parameters (names must not be "config" or "seed").
  std::vector<std::pair<std::string, std::string>> parameters;
  double radius = 0.5;  // /particles/all/radius
  // /h5md/creator version; empty = this build ("<kVersion> (<git describe>)"). resume() keeps
  // the version of the build that created the file.
  std::string creator_version;
  // Rough spheres: also write /particles/all/angular_velocity (every frame then needs
  // Snapshot::omega). resume() keeps what the file has.
  bool angular_velocity = false;
  // 3, or 2 for hard disks (docs/two-dimensions.md): two columns of position, velocity and
  // image, a 2 x 2 box. resume() and open_existing() take it from the file.
  int dimension = 3;
  // Mixtures (docs/mixtures.md): one diameter, mass and species label (-1: none) per grain
  // (empty: identical grains). resume() keeps what the file has.
  std::vector<double> diameter, mass;
  std::vector<std::int32_t> species;
};

// How much a file holds: what a checkpoint records so that a resume can cut the file back.
struct H5mdCounts {
  std::uint64_t frames = 0;
  std::map<std::string, std::uint64_t> observables;  // samples per observable

  // Text form for a checkpoint string section ("frames 12\nT 340\n...").
  std::string serialize() const;
  static H5mdCounts parse(std::string_view text);
  friend bool operator==(const H5mdCounts&, const H5mdCounts&) = default;
};

// The last frame of an H5MD trajectory as a starting state (system.init_file,
// docs/configuration.md): positions, lab-frame velocities, images, the cubic (square) box and
// its Lees-Edwards offset from box/edges, the shear rate from lees_edwards/shear_rate (0 if the
// file has none), the frame's time and step (as time and collision count), angular velocities if
// present, and the per-grain radius, mass and species datasets (a mixture's file has them all)
// as the radius, mass and species_index columns of an XYZ frame. Positions must lie in the cell
// centred on 0, as granshear writes them. `dimension` is the run's: a file with the other
// layout is refused. Errors are H5mdError "h5md <file>: <problem>".
XyzFrame read_h5md_frame(const std::filesystem::path& path, int dimension = 3);

// Whether the file is an HDF5 file (H5Fis_hdf5: the signature at offset 0 or after a user block);
// then it is read by read_h5md_frame.
bool is_hdf5_file(const std::filesystem::path& path);

class H5mdWriter {
 public:
  // Create `path` (replacing any existing file) for n_particles grains.
  H5mdWriter(const std::filesystem::path& path, std::size_t n_particles, const H5mdMetadata& meta);
  // Resume after a crash (the way a resumed run should open its trajectory): copy what the
  // checkpoint expects (`counts`) from the existing file into a fresh one next to it
  // ("<path>.tmp"), fsync it, rename it over `path`, and open that for appending. The old file
  // is only read, so a SIGKILL that left its HDF5 metadata half-updated cannot spoil the
  // continuation, and a crash during resume() leaves the old file as it was. Content (every
  // dataset and attribute) equals a run that was never interrupted; the cost is one copy of the
  // trajectory per resume.
  // `bytes_at_checkpoint` (0 = unknown): the file's size when the checkpoint was written (after
  // sync()). A file now shorter than that and shorter than the end its superblock records is
  // damaged (refused without handing it to HDF5, which does not survive every truncated file);
  // a cleanly closed file may be shorter (HDF5 frees space at its end on close) and is fine. A file
  // at least that long but shorter than the end its superblock records was cut off by a failed
  // write (full disk, file size limit) after the checkpoint: it is extended with zeros to that end
  // (only the part written after the checkpoint is missing; nothing else of the old file changes)
  // and then copied as usual.
  static H5mdWriter resume(const std::filesystem::path& path, std::size_t n_particles,
                           const H5mdCounts& counts, std::uint64_t bytes_at_checkpoint = 0);
  // Open a file written by H5mdWriter to append to it in place. Checks the layout and N. After
  // a clean stop (SIGINT/SIGTERM, close()) this and truncate() are enough; after a SIGKILL use
  // resume().
  static H5mdWriter open_existing(const std::filesystem::path& path, std::size_t n_particles);

  H5mdWriter(H5mdWriter&&) noexcept;
  H5mdWriter& operator=(H5mdWriter&&) noexcept;
  ~H5mdWriter();  // closes the file (errors ignored; call close() to see them)

  // Positions, velocities, images (zeros if the snapshot has none), box, Lees-Edwards offset.
  // Also the shear rate, stage index and alpha of the frame.
  void append_frame(const Snapshot& s, const H5mdFrameInfo& info = {});
  // The same frame from a snapshot of the file's particles given in pieces, in order (the grains'
  // rows written a piece at a time: no whole snapshot held).
  void append_frame(const SnapshotPieces& each, const H5mdFrameInfo& info = {});
  // One sample of a scalar or fixed-size vector observable; the group is created on first use,
  // later samples must have the same size. Names: letters, digits, '_', '-', '.'.
  void append_observable(std::string_view name, std::uint64_t step, double time, double value);
  void append_observable(std::string_view name, std::uint64_t step, double time,
                         std::span<const double> value);

  // Write everything to the operating system (H5Fflush) / and fsync the file.
  void flush();
  void sync();
  void close();

  std::uint64_t frames() const;
  std::uint64_t samples(std::string_view observable) const;  // 0 if it does not exist
  H5mdCounts counts() const;

  // Cut back to `c`: frames and every listed observable to their counts; observables that are
  // not listed (or listed with 0) are removed, as they did not exist at the checkpoint. Throws
  // if the file holds less than `c` (the file is older than the checkpoint). Flushes.
  void truncate(const H5mdCounts& c);
  // Keep the leading entries with step <= `step` in every time series (steps are
  // non-decreasing). Prefer truncate(counts) when two entries can share a step.
  void truncate_to_step(std::uint64_t step);

  const std::filesystem::path& path() const;
  std::size_t particles() const;

 private:
  struct Impl;
  explicit H5mdWriter(std::unique_ptr<Impl> impl);
  static H5mdWriter open_impl(const std::filesystem::path& path, std::size_t n_particles,
                              bool writable);
  std::unique_ptr<Impl> impl_;
};

}  // namespace granshear::io
