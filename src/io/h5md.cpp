#include "io/h5md.hpp"

#include <hdf5.h>
#include <pwd.h>
#include <stdio.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <limits>
#include <optional>
#include <type_traits>

#include "granshear/version.hpp"
#include "io/atomic_file.hpp"
#include "io/number_format.hpp"

namespace granshear::io {
namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(double) && std::is_standard_layout_v<Vec3>,
              "Vec3 must be three packed doubles to be written directly");
static_assert(sizeof(std::array<std::int32_t, 3>) == 3 * sizeof(std::int32_t));

constexpr const char* kParticles = "/particles/all";
constexpr const char* kFrameStep = "/particles/all/position/step";
constexpr const char* kFrameTime = "/particles/all/position/time";

// ---------------------------------------------------------------------------------------------
// RAII handles and error reporting

class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), closer_(o.closer_) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
      closer_ = o.closer_;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }
  void reset() {
    if (id_ >= 0 && closer_) closer_(id_);
    id_ = H5I_INVALID_HID;
  }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Give up ownership without closing.
  hid_t release() { return std::exchange(id_, H5I_INVALID_HID); }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

// Silences HDF5's automatic error printing while granshear code runs; errors become exceptions.
// Every entry point makes one first, so it is also where the library is told not to run its
// own clean-up at process exit (H5dont_atexit, which must precede every other HDF5 call): after
// a failed write (a full disk) HDF5 1.10 cannot close that file, and its exit handler then
// crashes closing it again (SIGSEGV instead of the run's exit code 1). Writers close their
// files in their destructors, before exit, so the handler has nothing left to do otherwise.
class QuietErrors {
 public:
  QuietErrors() {
    static const bool no_atexit = (H5dont_atexit(), true);
    (void)no_atexit;
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

herr_t collect_error(unsigned n, const H5E_error2_t* err, void* data) {
  auto* out = static_cast<std::vector<std::string>*>(data);
  if (err && err->desc && n < 8) out->emplace_back(err->desc);
  return 0;
}

// The HDF5 error stack in one line. A failed system call (a full disk: "file write failed: time
// = ..., errno = 28, error message = 'No space left on device', buf = ...") is put first as its
// system message, without the multi-line dump of addresses.
std::string hdf5_detail() {
  std::vector<std::string> msgs;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, collect_error, &msgs);
  H5Eclear2(H5E_DEFAULT);
  std::string system_error, s;
  for (std::string m : msgs) {
    const std::size_t k = m.find("error message = '");
    if (k != std::string::npos) {
      const std::size_t b = k + 17, e = m.find('\'', b);
      if (system_error.empty() && e != std::string::npos) system_error = m.substr(b, e - b);
      const std::size_t t = m.find(": time = ");
      if (t != std::string::npos) m.resize(t);
    }
    for (char& c : m) {
      if (c == '\n' || c == '\r') c = ' ';
    }
    if (m.empty()) continue;
    if (!s.empty()) s += "; ";
    s += m;
  }
  if (s.empty()) s = "HDF5 error";
  return system_error.empty() ? s : system_error + " (HDF5: " + s + ")";
}

struct Context {
  std::string path;
  [[noreturn]] void fail(const std::string& what) const {
    throw H5mdError("h5md " + path + ": " + what);
  }
  [[noreturn]] void fail_hdf5(const std::string& what) const {
    fail("cannot " + what + ": " + hdf5_detail());
  }
  hid_t check(hid_t id, const std::string& what) const {
    if (id < 0) fail_hdf5(what);
    return id;
  }
  void check_status(herr_t st, const std::string& what) const {
    if (st < 0) fail_hdf5(what);
  }
};

Handle plist(const Context& cx, hid_t cls) {
  return {cx.check(H5Pcreate(cls), "create a property list"), H5Pclose};
}

Handle make_group(const Context& cx, hid_t loc, const std::string& name) {
  Handle gcpl = plist(cx, H5P_GROUP_CREATE);
  cx.check_status(H5Pset_obj_track_times(gcpl.get(), 0), "set group properties");
  return {cx.check(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT),
                   "create group " + name),
          H5Gclose};
}

Handle open_group(const Context& cx, hid_t loc, const std::string& name) {
  return {cx.check(H5Gopen2(loc, name.c_str(), H5P_DEFAULT), "open group " + name), H5Gclose};
}

Handle open_dataset(const Context& cx, hid_t loc, const std::string& name) {
  return {cx.check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), "open dataset " + name), H5Dclose};
}

bool link_exists(hid_t loc, const std::string& path) {
  // Check every component so that a missing parent is not an error.
  std::size_t pos = path.front() == '/' ? 1 : 0;
  while (true) {
    const std::size_t e = path.find('/', pos);
    const std::string prefix = path.substr(0, e);
    if (H5Lexists(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (e == std::string::npos) return true;
    pos = e + 1;
  }
}

Handle simple_space(const Context& cx, const std::vector<hsize_t>& dims,
                    const std::vector<hsize_t>* maxdims = nullptr) {
  return {cx.check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(),
                                    maxdims ? maxdims->data() : nullptr),
                   "create a dataspace"),
          H5Sclose};
}

std::vector<hsize_t> dataset_dims(const Context& cx, hid_t ds) {
  Handle space{cx.check(H5Dget_space(ds), "get a dataspace"), H5Sclose};
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) cx.fail_hdf5("get a dataspace rank");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

// An extensible dataset [0][inner...] chunked as [chunk_rows][inner...].
Handle create_series(const Context& cx, hid_t loc, const std::string& name, hid_t file_type,
                     const std::vector<hsize_t>& inner, hsize_t chunk_rows,
                     std::vector<hsize_t> chunk_inner = {}) {
  std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk{chunk_rows};
  for (hsize_t d : inner) {
    dims.push_back(d);
    maxdims.push_back(d);
  }
  if (chunk_inner.empty()) chunk_inner = inner;
  for (hsize_t d : chunk_inner) chunk.push_back(std::max<hsize_t>(d, 1));
  Handle space = simple_space(cx, dims, &maxdims);
  Handle dcpl = plist(cx, H5P_DATASET_CREATE);
  cx.check_status(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()),
                  "set chunking of " + name);
  cx.check_status(H5Pset_obj_track_times(dcpl.get(), 0), "set dataset properties");
  return {cx.check(H5Dcreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(),
                              H5P_DEFAULT),
                   "create dataset " + name),
          H5Dclose};
}

// A fixed dataset written once.
void write_fixed(const Context& cx, hid_t loc, const std::string& name, hid_t file_type,
                 hid_t mem_type, const std::vector<hsize_t>& dims, const void* data) {
  Handle space = simple_space(cx, dims);
  Handle dcpl = plist(cx, H5P_DATASET_CREATE);
  cx.check_status(H5Pset_obj_track_times(dcpl.get(), 0), "set dataset properties");
  Handle ds{cx.check(H5Dcreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(),
                                H5P_DEFAULT),
                     "create dataset " + name),
            H5Dclose};
  cx.check_status(H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
                  "write dataset " + name);
}

// Append `rows` rows (inner dims given by the dataset) at index `row` (the dataset must hold
// exactly `row` rows).
void append_rows(const Context& cx, hid_t ds, hid_t mem_type, hsize_t row, hsize_t rows,
                 const void* data, const std::string& what) {
  std::vector<hsize_t> dims = dataset_dims(cx, ds);
  if (dims.empty()) cx.fail("dataset for " + what + " is not extensible");
  if (dims[0] != row) {
    cx.fail("dataset for " + what + " holds " + std::to_string(dims[0]) + " entries, expected " +
            std::to_string(row) + " (file modified or interrupted; truncate() it first)");
  }
  if (rows == 0) return;
  dims[0] = row + rows;
  cx.check_status(H5Dset_extent(ds, dims.data()), "extend the dataset of " + what);
  Handle fspace{cx.check(H5Dget_space(ds), "get a dataspace"), H5Sclose};
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = row;
  count[0] = rows;
  cx.check_status(H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr,
                                      count.data(), nullptr),
                  "select a hyperslab");
  Handle mspace = simple_space(cx, count);
  cx.check_status(H5Dwrite(ds, mem_type, mspace.get(), fspace.get(), H5P_DEFAULT, data),
                  "write " + what);
}

void append_row(const Context& cx, hid_t ds, hid_t mem_type, hsize_t row, const void* data,
                const std::string& what) {
  append_rows(cx, ds, mem_type, row, 1, data, what);
}

// A frame written in pieces: the row `row` added to a per-grain dataset [frames][n][d] (it must
// hold `row` rows), then its grains [begin, begin + count) written one piece at a time.
void extend_one_row(const Context& cx, hid_t ds, hsize_t row, const std::string& what) {
  std::vector<hsize_t> dims = dataset_dims(cx, ds);
  if (dims.size() < 2) cx.fail("dataset for " + what + " is not extensible per grain");
  if (dims[0] != row) {
    cx.fail("dataset for " + what + " holds " + std::to_string(dims[0]) + " entries, expected " +
            std::to_string(row) + " (file modified or interrupted; truncate() it first)");
  }
  dims[0] = row + 1;
  cx.check_status(H5Dset_extent(ds, dims.data()), "extend the dataset of " + what);
}

// The file and memory spaces of grains [begin, begin + count) of row `row` of a per-grain
// dataset [frames][n][d] with dimensions `dims` (write_grains and read_grains).
struct GrainSlab {
  Handle file, memory;
};
GrainSlab grain_slab(const Context& cx, hid_t ds, const std::vector<hsize_t>& dims, hsize_t row,
                     hsize_t begin, hsize_t count) {
  Handle fspace{cx.check(H5Dget_space(ds), "get a dataspace"), H5Sclose};
  std::vector<hsize_t> start(dims.size(), 0), n = dims;
  start[0] = row;
  n[0] = 1;
  start[1] = begin;
  n[1] = count;
  cx.check_status(
      H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr, n.data(), nullptr),
      "select a hyperslab");
  return {std::move(fspace), simple_space(cx, n)};
}

void write_grains(const Context& cx, hid_t ds, hid_t mem_type, hsize_t row, hsize_t begin,
                  hsize_t count, const void* data, const std::string& what) {
  if (count == 0) return;
  const GrainSlab slab = grain_slab(cx, ds, dataset_dims(cx, ds), row, begin, count);
  cx.check_status(H5Dwrite(ds, mem_type, slab.memory.get(), slab.file.get(), H5P_DEFAULT, data),
                  "write " + what);
}

// Grains [begin, begin + count) of row `row` of a per-grain dataset [frames][n][d] into `out`.
void read_grains(const Context& cx, hid_t ds, hid_t mem_type, hsize_t row, hsize_t begin,
                 hsize_t count, void* out, const std::string& what) {
  const std::vector<hsize_t> dims = dataset_dims(cx, ds);
  if (dims.size() < 2 || dims[0] <= row || dims[1] < begin + count) {
    cx.fail("dataset for " + what + " is too short");
  }
  if (count == 0) return;
  const GrainSlab slab = grain_slab(cx, ds, dims, row, begin, count);
  cx.check_status(H5Dread(ds, mem_type, slab.memory.get(), slab.file.get(), H5P_DEFAULT, out),
                  "read " + what);
}

// Read rows [row, row + rows) into `out` (which must have room for them).
void read_rows(const Context& cx, hid_t ds, hid_t mem_type, hsize_t row, hsize_t rows, void* out,
               const std::string& what) {
  std::vector<hsize_t> dims = dataset_dims(cx, ds);
  if (dims.empty() || dims[0] < row + rows) cx.fail("dataset for " + what + " is too short");
  if (rows == 0) return;
  Handle fspace{cx.check(H5Dget_space(ds), "get a dataspace"), H5Sclose};
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = row;
  count[0] = rows;
  cx.check_status(H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr,
                                      count.data(), nullptr),
                  "select a hyperslab");
  Handle mspace = simple_space(cx, count);
  cx.check_status(H5Dread(ds, mem_type, mspace.get(), fspace.get(), H5P_DEFAULT, out),
                  "read " + what);
}

void shrink(const Context& cx, hid_t ds, hsize_t rows, const std::string& what) {
  std::vector<hsize_t> dims = dataset_dims(cx, ds);
  if (dims.empty()) cx.fail("dataset for " + what + " is not extensible");
  if (dims[0] == rows) return;
  dims[0] = rows;
  cx.check_status(H5Dset_extent(ds, dims.data()), "truncate the dataset of " + what);
}

std::vector<std::int64_t> read_steps(const Context& cx, hid_t ds) {
  const auto dims = dataset_dims(cx, ds);
  std::vector<std::int64_t> steps(dims.empty() ? 0 : dims[0]);
  if (!steps.empty()) {
    cx.check_status(H5Dread(ds, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, steps.data()),
                    "read steps");
  }
  return steps;
}

hsize_t count_up_to(const std::vector<std::int64_t>& steps, std::uint64_t step) {
  const auto s = static_cast<std::int64_t>(step);
  hsize_t n = 0;
  while (n < steps.size() && steps[n] <= s) ++n;
  return n;
}

// ---- attributes

void attr_string(const Context& cx, hid_t loc, const std::string& name, const std::string& v) {
  Handle type{cx.check(H5Tcopy(H5T_C_S1), "copy a string type"), H5Tclose};
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  Handle space{cx.check(H5Screate(H5S_SCALAR), "create a dataspace"), H5Sclose};
  Handle attr{
      cx.check(H5Acreate2(loc, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
               "create attribute " + name),
      H5Aclose};
  const char* p = v.c_str();
  cx.check_status(H5Awrite(attr.get(), type.get(), &p), "write attribute " + name);
}

template <class T>
void attr_scalar(const Context& cx, hid_t loc, const std::string& name, hid_t file_type,
                 hid_t mem_type, T v) {
  Handle space{cx.check(H5Screate(H5S_SCALAR), "create a dataspace"), H5Sclose};
  Handle attr{
      cx.check(H5Acreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
               "create attribute " + name),
      H5Aclose};
  cx.check_status(H5Awrite(attr.get(), mem_type, &v), "write attribute " + name);
}

void attr_int_array(const Context& cx, hid_t loc, const std::string& name,
                    const std::vector<std::int32_t>& v) {
  Handle space = simple_space(cx, {v.size()});
  Handle attr{
      cx.check(H5Acreate2(loc, name.c_str(), H5T_STD_I32LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
               "create attribute " + name),
      H5Aclose};
  cx.check_status(H5Awrite(attr.get(), H5T_NATIVE_INT32, v.data()), "write attribute " + name);
}

// Fixed-length strings (as H5MD readers expect for box/boundary).
void attr_fixed_strings(const Context& cx, hid_t loc, const std::string& name,
                        const std::vector<std::string>& v) {
  std::size_t len = 1;
  for (const auto& s : v) len = std::max(len, s.size());
  std::string buf(len * v.size(), '\0');
  for (std::size_t i = 0; i < v.size(); ++i)
    std::memcpy(buf.data() + i * len, v[i].data(), v[i].size());
  Handle type{cx.check(H5Tcopy(H5T_C_S1), "copy a string type"), H5Tclose};
  H5Tset_size(type.get(), len);
  H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
  Handle space = simple_space(cx, {v.size()});
  Handle attr{
      cx.check(H5Acreate2(loc, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
               "create attribute " + name),
      H5Aclose};
  cx.check_status(H5Awrite(attr.get(), type.get(), buf.data()), "write attribute " + name);
}

std::string read_attr_string(const Context& cx, hid_t loc, const std::string& name) {
  Handle attr{cx.check(H5Aopen(loc, name.c_str(), H5P_DEFAULT), "open attribute " + name),
              H5Aclose};
  Handle type{cx.check(H5Aget_type(attr.get()), "get the type of attribute " + name), H5Tclose};
  if (H5Tget_class(type.get()) != H5T_STRING) cx.fail("attribute " + name + " is not a string");
  if (H5Tis_variable_str(type.get()) > 0) {
    Handle mem{cx.check(H5Tcopy(H5T_C_S1), "copy a string type"), H5Tclose};
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
    char* p = nullptr;
    cx.check_status(H5Aread(attr.get(), mem.get(), &p), "read attribute " + name);
    std::string v = p ? p : "";
    if (p) H5free_memory(p);
    return v;
  }
  const std::size_t size = H5Tget_size(type.get());
  std::string buf(size, '\0');
  cx.check_status(H5Aread(attr.get(), type.get(), buf.data()), "read attribute " + name);
  return buf.substr(0, buf.find('\0'));
}

std::uint64_t read_attr_u64(const Context& cx, hid_t loc, const std::string& name) {
  Handle attr{cx.check(H5Aopen(loc, name.c_str(), H5P_DEFAULT), "open attribute " + name),
              H5Aclose};
  std::uint64_t v = 0;
  cx.check_status(H5Aread(attr.get(), H5T_NATIVE_UINT64, &v), "read attribute " + name);
  return v;
}

// The names of the `count` attributes or links of loc, by index in name order. name_by_idx is
// H5Aget_name_by_idx or H5Lget_name_by_idx (same signature up to the return type).
template <class NameByIdx>
std::vector<std::string> names_by_index(const Context& cx, hid_t loc, hsize_t count,
                                        NameByIdx name_by_idx, const std::string& what) {
  std::vector<std::string> names;
  for (hsize_t i = 0; i < count; ++i) {
    const auto len = name_by_idx(loc, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (len < 0) cx.fail_hdf5(what);
    std::string name(static_cast<std::size_t>(len), '\0');
    name_by_idx(loc, ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(),
                static_cast<std::size_t>(len) + 1, H5P_DEFAULT);
    names.push_back(std::move(name));
  }
  return names;
}

std::vector<std::string> attribute_names(const Context& cx, hid_t loc, const std::string& what) {
  H5O_info_t info{};
  cx.check_status(H5Oget_info2(loc, &info, H5O_INFO_NUM_ATTRS), "inspect " + what);
  return names_by_index(cx, loc, info.num_attrs, H5Aget_name_by_idx,
                        "list the attributes of " + what);
}

bool valid_observable_name(std::string_view n) {
  if (n.empty() || n.size() > 200 || n.front() == '.') return false;
  for (char c : n) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}

std::vector<std::string> member_names(const Context& cx, hid_t group, const std::string& what) {
  H5G_info_t info{};
  cx.check_status(H5Gget_info(group, &info), "list " + what);
  return names_by_index(cx, group, info.nlinks, H5Lget_name_by_idx, "list " + what);
}

}  // namespace

// ---------------------------------------------------------------------------------------------

std::string H5mdCounts::serialize() const {
  std::string s = "frames " + std::to_string(frames) + "\n";
  for (const auto& [name, n] : observables) s += name + " " + std::to_string(n) + "\n";
  return s;
}

H5mdCounts H5mdCounts::parse(std::string_view text) {
  H5mdCounts c;
  bool have_frames = false;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t e = text.find('\n', pos);
    if (e == std::string_view::npos) e = text.size();
    const std::string_view line = text.substr(pos, e - pos);
    pos = e + 1;
    if (line.empty()) continue;
    const std::size_t sp = line.rfind(' ');
    const auto n =
        sp == std::string_view::npos ? std::nullopt : parse_int<std::uint64_t>(line.substr(sp + 1));
    if (!n) throw H5mdError("h5md: malformed counts line '" + std::string(line) + "'");
    const std::string name(line.substr(0, sp));
    if (name == "frames" && !have_frames) {
      c.frames = *n;
      have_frames = true;
    } else {
      c.observables[name] = *n;
    }
  }
  if (!have_frames) throw H5mdError("h5md: counts text has no 'frames' line");
  return c;
}

// H5MD 1.1 units module (/h5md/modules/units): `unit` attributes on value and time datasets, in
// the reduced units of the simulation (docs/output-formats.md): sigma (grain diameter), m (grain
// mass), E (the energy unit; k_B = 1, so temperatures are energies), tau = sigma sqrt(m / E).
constexpr const char* kTimeUnit = "tau";

// The unit of an observable's value; nullptr for dimensionless or mixed ones (Z, mode
// amplitudes) and ones without a fixed unit.
// `dim`: the dimension of the file (pressure per unit area and density per area in 2-D).
const char* observable_unit(std::string_view name, int dim) {
  if (name == "T" || name == "T_local" || name == "temperature_tensor") return "E";
  if (name == "pressure_tensor") return dim == 2 ? "E sigma-2" : "E sigma-3";
  if (name == "collision_rate") return "tau-1";
  if (name == "momentum") return "m sigma tau-1";
  if (name.starts_with("profile_")) {
    if (name.ends_with("_density")) return dim == 2 ? "sigma-2" : "sigma-3";
    if (name.ends_with("_ux")) return "sigma tau-1";
    if (name.ends_with("_T")) return "E";
  }
  return nullptr;
}

struct H5mdWriter::Impl {
  std::filesystem::path path;
  Context cx;
  std::size_t n = 0;
  int dimension = 3;  // 2: hard disks, position / velocity / image / edges without the z lanes
  // 2-D frames: the x, y columns of the snapshot (reused between frames).
  std::vector<double> packed_r, packed_v;
  std::vector<std::int32_t> packed_image;
  Handle file;
  // Frame elements: value datasets (position first, which owns step and time).
  struct Element {
    std::string name;
    Handle value;
    hid_t mem_type;
  };
  Handle frame_step, frame_time;
  std::vector<Element> elements;
  Handle angular_velocity;  // rough spheres only (invalid: the file has none)
  std::uint64_t nframes = 0;

  struct Observable {
    Handle step, time, value;
    std::size_t dim = 0;  // 0 = scalar
    std::uint64_t n = 0;
  };
  std::map<std::string, Observable, std::less<>> observables;
  Handle observables_group;

  static constexpr const char* kElementNames[] = {"position",
                                                  "velocity",
                                                  "image",
                                                  "box/edges",
                                                  "lees_edwards/offset",
                                                  "lees_edwards/direction",
                                                  "lees_edwards/normal",
                                                  "lees_edwards/shear_rate",
                                                  "stage",
                                                  "alpha"};
  // The elements from lees_edwards/shear_rate on were added later: a file written before them
  // lacks them (Element::value invalid); resume() rebuilds such a file with them filled in.
  static constexpr std::size_t kFirstOptionalElement = 7;

  void open_frame_datasets() {
    frame_step = open_dataset(cx, file.get(), kFrameStep);
    frame_time = open_dataset(cx, file.get(), kFrameTime);
    elements.clear();
    for (const char* e : kElementNames) {
      const std::string p = std::string(kParticles) + "/" + e + "/value";
      const hid_t mem =
          (std::string_view(e) == "image" || std::string_view(e).ends_with("direction") ||
           std::string_view(e).ends_with("normal") || std::string_view(e) == "stage")
              ? H5T_NATIVE_INT32
              : H5T_NATIVE_DOUBLE;
      const bool optional = elements.size() >= kFirstOptionalElement;
      elements.push_back(
          {e, optional && !link_exists(file.get(), p) ? Handle{} : open_dataset(cx, file.get(), p),
           mem});
    }
    const std::string w = std::string(kParticles) + "/angular_velocity/value";
    angular_velocity = link_exists(file.get(), w) ? open_dataset(cx, file.get(), w) : Handle{};
  }

  Observable& observable(std::string_view name, std::size_t dim) {
    auto it = observables.find(name);
    if (it != observables.end()) {
      if (it->second.dim != dim) {
        cx.fail("observable '" + std::string(name) + "' has " +
                (it->second.dim ? std::to_string(it->second.dim) + " components" : "1 value") +
                " per sample, got " + (dim ? std::to_string(dim) + " components" : "1 value"));
      }
      return it->second;
    }
    if (!valid_observable_name(name)) {
      cx.fail("invalid observable name '" + std::string(name) +
              "' (letters, digits, '_', '-', '.')");
    }
    const std::string n(name);
    Handle g = make_group(cx, observables_group.get(), n);
    Observable o;
    o.dim = dim;
    o.step = create_series(cx, g.get(), "step", H5T_STD_I64LE, {}, 1024);
    o.time = create_series(cx, g.get(), "time", H5T_IEEE_F64LE, {}, 1024);
    attr_string(cx, o.time.get(), "unit", kTimeUnit);
    if (dim == 0) {
      o.value = create_series(cx, g.get(), "value", H5T_IEEE_F64LE, {}, 1024);
    } else {
      o.value = create_series(cx, g.get(), "value", H5T_IEEE_F64LE, {dim},
                              std::max<hsize_t>(1, 4096 / dim));
    }
    if (const char* u = observable_unit(name, dimension)) attr_string(cx, o.value.get(), "unit", u);
    return observables.emplace(n, std::move(o)).first->second;
  }

  void load_observables() {
    observables.clear();
    observables_group = open_group(cx, file.get(), "/observables");
    const auto names = member_names(cx, observables_group.get(), "/observables");
    for (const auto& name : names) {
      Observable o;
      const std::string base = "/observables/" + name + "/";
      o.step = open_dataset(cx, file.get(), base + "step");
      o.time = open_dataset(cx, file.get(), base + "time");
      o.value = open_dataset(cx, file.get(), base + "value");
      const auto vd = dataset_dims(cx, o.value.get());
      const auto sd = dataset_dims(cx, o.step.get());
      const auto td = dataset_dims(cx, o.time.get());
      if (vd.empty() || vd.size() > 2 || sd.size() != 1 || td.size() != 1) {
        cx.fail("observable '" + name + "' does not have the shape granshear writes");
      }
      o.dim = vd.size() == 2 ? vd[1] : 0;
      o.n = std::min({vd[0], sd[0], td[0]});
      observables.emplace(name, std::move(o));
    }
  }
};

H5mdWriter::H5mdWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
H5mdWriter::H5mdWriter(H5mdWriter&&) noexcept = default;
H5mdWriter& H5mdWriter::operator=(H5mdWriter&&) noexcept = default;

H5mdWriter::~H5mdWriter() {
  if (!impl_) return;
  try {
    close();
  } catch (...) {
  }
}

namespace {

Handle file_access_plist(const Context& cx) {
  Handle fapl = plist(cx, H5P_FILE_ACCESS);
  // HDF5 1.8 object formats: readable by every h5py / HDF5 >= 1.8, large attributes allowed,
  // and no superblock "file open" flag that would have to be cleared after a crash.
  cx.check_status(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V18),
                  "set library version bounds");
  // Refuse to close the file while objects are still open (catches handle leaks).
  cx.check_status(H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_SEMI), "set the close degree");
  // Use file locks where the file system has them; do not fail where it does not (NFS).
  cx.check_status(H5Pset_file_locking(fapl.get(), 1, 1), "set file locking");
  return fapl;
}

}  // namespace

H5mdWriter::H5mdWriter(const std::filesystem::path& path, std::size_t n_particles,
                       const H5mdMetadata& meta)
    : impl_(std::make_unique<Impl>()) {
  QuietErrors quiet;
  Impl& m = *impl_;
  m.path = path;
  m.cx.path = path.string();
  m.n = n_particles;
  m.dimension = meta.dimension;
  const Context& cx = m.cx;
  if (n_particles == 0) cx.fail("cannot write a trajectory of 0 particles");
  if (meta.dimension != 2 && meta.dimension != 3) {
    cx.fail("dimension " + std::to_string(meta.dimension) + " is not 2 or 3");
  }
  if (meta.dimension == 2 && meta.angular_velocity) {
    cx.fail("angular velocities (rough spheres) are not written in 2-D");
  }
  for (const auto& [k, v] : meta.parameters) {
    if (k.empty() || k == "config" || k == "seed" || k.find('/') != std::string::npos) {
      cx.fail("invalid /parameters attribute name '" + k + "'");
    }
  }

  Handle fapl = file_access_plist(cx);
  Handle fcpl = plist(cx, H5P_FILE_CREATE);
  m.file = Handle{
      cx.check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), "create the file"),
      H5Fclose};
  const hid_t f = m.file.get();

  {  // /h5md
    Handle h5md = make_group(cx, f, "h5md");
    attr_int_array(cx, h5md.get(), "version", {1, 1});
    Handle author = make_group(cx, h5md.get(), "author");
    attr_string(cx, author.get(), "name", meta.author);
    Handle modules = make_group(cx, h5md.get(), "modules");
    Handle units = make_group(cx, modules.get(), "units");
    attr_int_array(cx, units.get(), "version", {1, 0});
    attr_string(cx, units.get(), "system", "reduced");
    attr_string(cx, units.get(), "sigma", "grain diameter (length unit)");
    attr_string(cx, units.get(), "m", "grain mass (mass unit)");
    attr_string(cx, units.get(), "E", "energy unit; k_B = 1, so temperatures are in E");
    attr_string(cx, units.get(), "tau", "time unit sigma sqrt(m / E)");
    Handle creator = make_group(cx, h5md.get(), "creator");
    attr_string(cx, creator.get(), "name", "granshear");
    attr_string(cx, creator.get(), "version",
                meta.creator_version.empty() ? std::string(kVersion) + " (" + kGitDescribe + ")"
                                             : meta.creator_version);
  }
  {  // /particles/all
    Handle particles = make_group(cx, f, "particles");
    Handle all = make_group(cx, particles.get(), "all");
    const hsize_t N = n_particles;
    const hsize_t D = static_cast<hsize_t>(meta.dimension);
    const hsize_t chunk_particles = std::min<hsize_t>(N, (1u << 20) / 24);  // ~1 MiB chunks
    auto element = [&](hid_t loc, const std::string& name) { return make_group(cx, loc, name); };

    auto unit = [&](const Handle& ds, const char* u) { attr_string(cx, ds.get(), "unit", u); };
    Handle pos = element(all.get(), "position");
    create_series(cx, pos.get(), "step", H5T_STD_I64LE, {}, 256);
    unit(create_series(cx, pos.get(), "time", H5T_IEEE_F64LE, {}, 256), kTimeUnit);
    unit(create_series(cx, pos.get(), "value", H5T_IEEE_F64LE, {N, D}, 1, {chunk_particles, D}),
         "sigma");
    Handle vel = element(all.get(), "velocity");
    unit(create_series(cx, vel.get(), "value", H5T_IEEE_F64LE, {N, D}, 1, {chunk_particles, D}),
         "sigma tau-1");
    Handle img = element(all.get(), "image");
    create_series(cx, img.get(), "value", H5T_STD_I32LE, {N, D}, 1, {chunk_particles, D});
    if (meta.angular_velocity) {
      Handle ang = element(all.get(), "angular_velocity");
      unit(create_series(cx, ang.get(), "value", H5T_IEEE_F64LE, {N, 3}, 1, {chunk_particles, 3}),
           "tau-1");
    }

    const bool sizes = !meta.diameter.empty();  // a mixture (docs/mixtures.md)
    if (sizes && (meta.diameter.size() != N || meta.mass.size() != N ||
                  (!meta.species.empty() && meta.species.size() != N))) {
      throw H5mdError("h5md: a mixture needs one diameter and mass (and species label) per grain");
    }
    std::vector<std::int32_t> species(N, 0);
    if (sizes && !meta.species.empty()) {
      for (std::size_t i = 0; i < N; ++i) species[i] = std::max<std::int32_t>(meta.species[i], 0);
    }
    write_fixed(cx, all.get(), "species", H5T_STD_I32LE, H5T_NATIVE_INT32, {N}, species.data());
    std::vector<double> radius(N, meta.radius);
    if (sizes) {
      for (std::size_t i = 0; i < N; ++i) radius[i] = 0.5 * meta.diameter[i];
    }
    write_fixed(cx, all.get(), "radius", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {N}, radius.data());
    unit(open_dataset(cx, all.get(), "radius"), "sigma");
    if (sizes) {
      write_fixed(cx, all.get(), "diameter", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {N},
                  meta.diameter.data());
      unit(open_dataset(cx, all.get(), "diameter"), "sigma");
      write_fixed(cx, all.get(), "mass", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {N}, meta.mass.data());
      unit(open_dataset(cx, all.get(), "mass"), "m");
    }

    Handle box = element(all.get(), "box");
    attr_scalar<std::int32_t>(cx, box.get(), "dimension", H5T_STD_I32LE, H5T_NATIVE_INT32,
                              meta.dimension);
    attr_fixed_strings(cx, box.get(), "boundary",
                       std::vector<std::string>(static_cast<std::size_t>(D), "periodic"));
    Handle edges = element(box.get(), "edges");
    unit(create_series(cx, edges.get(), "value", H5T_IEEE_F64LE, {D, D}, 64), "sigma");

    Handle le = element(all.get(), "lees_edwards");
    Handle off = element(le.get(), "offset");
    unit(create_series(cx, off.get(), "value", H5T_IEEE_F64LE, {1}, 256), "sigma");
    Handle dir = element(le.get(), "direction");
    create_series(cx, dir.get(), "value", H5T_STD_I32LE, {1}, 256);
    Handle nor = element(le.get(), "normal");
    create_series(cx, nor.get(), "value", H5T_STD_I32LE, {1}, 256);
    // Per frame, so that the offset can be recomputed and the stages told apart: the shear rate
    // a in force (offset = integral of a L dt, mod L), the stage index and its alpha.
    Handle rate = element(le.get(), "shear_rate");
    unit(create_series(cx, rate.get(), "value", H5T_IEEE_F64LE, {1}, 256), "tau-1");
    Handle stage = element(all.get(), "stage");
    create_series(cx, stage.get(), "value", H5T_STD_I32LE, {}, 256);
    Handle alpha = element(all.get(), "alpha");
    create_series(cx, alpha.get(), "value", H5T_IEEE_F64LE, {}, 256);
  }
  {  // hard links to the shared step and time
    Handle lcpl = plist(cx, H5P_LINK_CREATE);
    for (const char* e : Impl::kElementNames) {
      if (std::string_view(e) == "position") continue;
      for (const char* st : {"step", "time"}) {
        const std::string dst = std::string(kParticles) + "/" + e + "/" + st;
        const std::string src = std::string(kParticles) + "/position/" + st;
        cx.check_status(H5Lcreate_hard(f, src.c_str(), f, dst.c_str(), lcpl.get(), H5P_DEFAULT),
                        "link " + dst);
      }
    }
  }
  m.observables_group = make_group(cx, f, "observables");
  {  // /parameters
    Handle params = make_group(cx, f, "parameters");
    attr_string(cx, params.get(), "config", meta.config_toml);
    attr_scalar<std::uint64_t>(cx, params.get(), "seed", H5T_STD_U64LE, H5T_NATIVE_UINT64,
                               meta.seed);
    for (const auto& [k, v] : meta.parameters) attr_string(cx, params.get(), k, v);
  }
  m.open_frame_datasets();
  // The empty layout reaches the disk before anything else can go wrong.
  cx.check_status(H5Fflush(f, H5F_SCOPE_GLOBAL), "flush the file");
}

std::string h5md_author(const std::string& configured) {
  if (!configured.empty()) return configured;
  if (const char* a = std::getenv("GRANSHEAR_AUTHOR"); a && *a) return a;
  struct passwd pw {};
  struct passwd* found = nullptr;
  char buf[4096];
  if (getpwuid_r(geteuid(), &pw, buf, sizeof buf, &found) == 0 && found && found->pw_name &&
      *found->pw_name) {
    return found->pw_name;
  }
  for (const char* var : {"USER", "LOGNAME"}) {
    if (const char* a = std::getenv(var); a && *a) return a;
  }
  return "unknown";
}

H5mdWriter H5mdWriter::open_existing(const std::filesystem::path& path, std::size_t n_particles) {
  return open_impl(path, n_particles, true);
}

H5mdWriter H5mdWriter::open_impl(const std::filesystem::path& path, std::size_t n_particles,
                                 bool writable) {
  QuietErrors quiet;
  auto impl = std::make_unique<Impl>();
  Impl& m = *impl;
  m.path = path;
  m.cx.path = path.string();
  m.n = n_particles;
  const Context& cx = m.cx;
  if (!std::filesystem::exists(path)) cx.fail("cannot open the file: it does not exist");
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    cx.fail("not an HDF5 file (or damaged beyond repair)");
  }
  Handle fapl = file_access_plist(cx);
  m.file =
      Handle{cx.check(H5Fopen(path.c_str(), writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY, fapl.get()),
                      "open the file"),
             H5Fclose};
  const hid_t f = m.file.get();
  for (const char* required : {"/h5md", kFrameStep, kFrameTime, "/observables"}) {
    if (!link_exists(f, required)) {
      cx.fail(std::string("is not a granshear H5MD file (missing ") + required + ")");
    }
  }
  m.open_frame_datasets();
  const auto pd = dataset_dims(cx, m.elements[0].value.get());
  if (pd.size() != 3 || (pd[2] != 3 && pd[2] != 2)) {
    cx.fail("position/value does not have shape [frame][N][3] or [frame][N][2]");
  }
  m.dimension = static_cast<int>(pd[2]);
  for (std::size_t e = 1; e <= 3; ++e) {  // velocity, image, box/edges
    const auto d = dataset_dims(cx, m.elements[e].value.get());
    if (d.size() != 3 || d[2] != pd[2] || (e < 3 && d[1] != pd[1]) || (e == 3 && d[1] != pd[2])) {
      cx.fail(m.elements[e].name + "/value does not match the " + std::to_string(m.dimension) +
              "-D layout of position/value");
    }
  }
  if (m.dimension == 2 && m.angular_velocity.valid()) {
    cx.fail("has angular velocities in a 2-D layout, which granshear does not write");
  }
  if (pd[1] != n_particles) {
    cx.fail("holds " + std::to_string(pd[1]) + " particles, the run has " +
            std::to_string(n_particles));
  }
  m.nframes = dataset_dims(cx, m.frame_step.get()).at(0);
  m.load_observables();
  return H5mdWriter(std::move(impl));
}

void H5mdWriter::append_frame(const Snapshot& s, const H5mdFrameInfo& info) {
  QuietErrors quiet;
  Impl& m = *impl_;
  const Context& cx = m.cx;
  if (!m.file.valid()) cx.fail("file is closed");
  if (s.r.size() != m.n || s.v.size() != m.n || (!s.image.empty() && s.image.size() != m.n)) {
    cx.fail("snapshot has " + std::to_string(s.r.size()) + " positions, " +
            std::to_string(s.v.size()) + " velocities and " + std::to_string(s.image.size()) +
            " images; the file holds " + std::to_string(m.n) + " particles");
  }
  const hsize_t row = m.nframes;
  const std::int64_t step = static_cast<std::int64_t>(s.collisions);
  append_row(cx, m.frame_step.get(), H5T_NATIVE_INT64, row, &step, "frame step");
  append_row(cx, m.frame_time.get(), H5T_NATIVE_DOUBLE, row, &s.time, "frame time");
  std::vector<std::int32_t> zeros;
  const void* image = s.image.data();
  if (s.image.empty()) {
    zeros.assign(3 * m.n, 0);
    image = zeros.data();
  }
  const double L = s.L;
  const double edges3[9] = {L, 0, 0, s.offset, L, 0, 0, 0, L};
  const double edges2[4] = {L, 0, s.offset, L};
  const void* positions = s.r.data();
  const void* velocities = s.v.data();
  const void* edges = edges3;
  if (m.dimension == 2) {
    // Hard disks: z and v_z are exactly 0 (docs/two-dimensions.md); the file has x and y only.
    m.packed_r.resize(2 * m.n);
    m.packed_v.resize(2 * m.n);
    m.packed_image.resize(2 * m.n);
    const auto* img = static_cast<const std::int32_t*>(image);
    for (std::size_t i = 0; i < m.n; ++i) {
      m.packed_r[2 * i] = s.r[i].x;
      m.packed_r[2 * i + 1] = s.r[i].y;
      m.packed_v[2 * i] = s.v[i].x;
      m.packed_v[2 * i + 1] = s.v[i].y;
      m.packed_image[2 * i] = img[3 * i];
      m.packed_image[2 * i + 1] = img[3 * i + 1];
    }
    positions = m.packed_r.data();
    velocities = m.packed_v.data();
    image = m.packed_image.data();
    edges = edges2;
  }
  const std::int32_t direction = 0, normal = 1;
  const void* data[] = {positions,  velocities, image,         edges,       &s.offset,
                        &direction, &normal,    &s.shear_rate, &info.stage, &info.alpha};
  static_assert(std::size(data) == std::size(Impl::kElementNames));
  for (const auto& e : m.elements) {
    if (!e.value.valid()) {
      cx.fail("has no " + e.name +
              " element (written by an older granshear); it can be resumed, which adds it, but "
              "not appended to in place");
    }
  }
  if (m.angular_velocity.valid() && s.omega.size() != m.n) {
    cx.fail("has angular velocities (rough spheres), but the snapshot has " +
            std::to_string(s.omega.size()) + " for " + std::to_string(m.n) + " particles");
  }
  for (std::size_t i = 0; i < m.elements.size(); ++i) {
    append_row(cx, m.elements[i].value.get(), m.elements[i].mem_type, row, data[i],
               m.elements[i].name);
  }
  if (m.angular_velocity.valid()) {
    append_row(cx, m.angular_velocity.get(), H5T_NATIVE_DOUBLE, row, s.omega.data(),
               "angular_velocity");
  }
  ++m.nframes;
}

void H5mdWriter::append_frame(const SnapshotPieces& each, const H5mdFrameInfo& info) {
  QuietErrors quiet;
  Impl& m = *impl_;
  const Context& cx = m.cx;
  if (!m.file.valid()) cx.fail("file is closed");
  for (const auto& e : m.elements) {
    if (!e.value.valid()) {
      cx.fail("has no " + e.name +
              " element (written by an older granshear); it can be resumed, which adds it, but "
              "not appended to in place");
    }
  }
  const hsize_t row = m.nframes;
  // The per-grain elements (position, velocity, image; spins) a piece at a time, then the rest.
  constexpr std::size_t kGrainElements = 3;
  Snapshot head;  // the scalars
  std::size_t done = 0;
  bool first = true;
  std::vector<std::int32_t> zeros;
  each([&](const Snapshot& s) {
    const std::size_t k = s.size();
    if (s.v.size() != k || (!s.image.empty() && s.image.size() != k) || done + k > m.n) {
      cx.fail("snapshot piece has " + std::to_string(k) + " positions, " +
              std::to_string(s.v.size()) + " velocities and " + std::to_string(s.image.size()) +
              " images after " + std::to_string(done) + " grains; the file holds " +
              std::to_string(m.n) + " particles");
    }
    if (m.angular_velocity.valid() && s.omega.size() != k) {
      cx.fail("has angular velocities (rough spheres), but a snapshot piece has " +
              std::to_string(s.omega.size()) + " for " + std::to_string(k) + " particles");
    }
    if (first) {
      head.L = s.L;
      head.offset = s.offset;
      head.shear_rate = s.shear_rate;
      head.time = s.time;
      head.collisions = s.collisions;
      for (std::size_t i = 0; i < kGrainElements; ++i) {
        extend_one_row(cx, m.elements[i].value.get(), row, m.elements[i].name);
      }
      if (m.angular_velocity.valid()) {
        extend_one_row(cx, m.angular_velocity.get(), row, "angular_velocity");
      }
      first = false;
    }
    const void* image = s.image.data();
    if (s.image.empty()) {
      zeros.assign(3 * k, 0);
      image = zeros.data();
    }
    const void* positions = s.r.data();
    const void* velocities = s.v.data();
    if (m.dimension == 2) {  // x and y only, as append_frame(Snapshot) writes them
      m.packed_r.resize(2 * k);
      m.packed_v.resize(2 * k);
      m.packed_image.resize(2 * k);
      const auto* img = static_cast<const std::int32_t*>(image);
      for (std::size_t i = 0; i < k; ++i) {
        m.packed_r[2 * i] = s.r[i].x;
        m.packed_r[2 * i + 1] = s.r[i].y;
        m.packed_v[2 * i] = s.v[i].x;
        m.packed_v[2 * i + 1] = s.v[i].y;
        m.packed_image[2 * i] = img[3 * i];
        m.packed_image[2 * i + 1] = img[3 * i + 1];
      }
      positions = m.packed_r.data();
      velocities = m.packed_v.data();
      image = m.packed_image.data();
    }
    const void* data[kGrainElements] = {positions, velocities, image};
    for (std::size_t i = 0; i < kGrainElements; ++i) {
      write_grains(cx, m.elements[i].value.get(), m.elements[i].mem_type, row, done, k, data[i],
                   m.elements[i].name);
    }
    if (m.angular_velocity.valid()) {
      write_grains(cx, m.angular_velocity.get(), H5T_NATIVE_DOUBLE, row, done, k, s.omega.data(),
                   "angular_velocity");
    }
    done += k;
  });
  if (done != m.n) {
    cx.fail("snapshot has " + std::to_string(done) + " grains; the file holds " +
            std::to_string(m.n) + " particles");
  }
  if (m.dimension == 2) {  // the pieces' scratch is not kept between frames
    std::vector<double>().swap(m.packed_r);
    std::vector<double>().swap(m.packed_v);
    std::vector<std::int32_t>().swap(m.packed_image);
  }
  const std::int64_t step = static_cast<std::int64_t>(head.collisions);
  append_row(cx, m.frame_step.get(), H5T_NATIVE_INT64, row, &step, "frame step");
  append_row(cx, m.frame_time.get(), H5T_NATIVE_DOUBLE, row, &head.time, "frame time");
  const double L = head.L;
  const double edges3[9] = {L, 0, 0, head.offset, L, 0, 0, 0, L};
  const double edges2[4] = {L, 0, head.offset, L};
  const void* edges = m.dimension == 2 ? static_cast<const void*>(edges2) : edges3;
  const std::int32_t direction = 0, normal = 1;
  const void* data[] = {nullptr,    nullptr, nullptr,          edges,       &head.offset,
                        &direction, &normal, &head.shear_rate, &info.stage, &info.alpha};
  static_assert(std::size(data) == std::size(Impl::kElementNames));
  for (std::size_t i = kGrainElements; i < m.elements.size(); ++i) {
    append_row(cx, m.elements[i].value.get(), m.elements[i].mem_type, row, data[i],
               m.elements[i].name);
  }
  ++m.nframes;
}

void H5mdWriter::append_observable(std::string_view name, std::uint64_t step, double time,
                                   double value) {
  QuietErrors quiet;
  Impl& m = *impl_;
  if (!m.file.valid()) m.cx.fail("file is closed");
  auto& o = m.observable(name, 0);
  const std::int64_t st = static_cast<std::int64_t>(step);
  const std::string what = "observable " + std::string(name);
  append_row(m.cx, o.step.get(), H5T_NATIVE_INT64, o.n, &st, what + " step");
  append_row(m.cx, o.time.get(), H5T_NATIVE_DOUBLE, o.n, &time, what + " time");
  append_row(m.cx, o.value.get(), H5T_NATIVE_DOUBLE, o.n, &value, what);
  ++o.n;
}

void H5mdWriter::append_observable(std::string_view name, std::uint64_t step, double time,
                                   std::span<const double> value) {
  QuietErrors quiet;
  Impl& m = *impl_;
  if (!m.file.valid()) m.cx.fail("file is closed");
  if (value.empty()) m.cx.fail("observable '" + std::string(name) + "': empty vector");
  auto& o = m.observable(name, value.size());
  const std::int64_t st = static_cast<std::int64_t>(step);
  const std::string what = "observable " + std::string(name);
  append_row(m.cx, o.step.get(), H5T_NATIVE_INT64, o.n, &st, what + " step");
  append_row(m.cx, o.time.get(), H5T_NATIVE_DOUBLE, o.n, &time, what + " time");
  append_row(m.cx, o.value.get(), H5T_NATIVE_DOUBLE, o.n, value.data(), what);
  ++o.n;
}

void H5mdWriter::flush() {
  QuietErrors quiet;
  Impl& m = *impl_;
  if (!m.file.valid()) return;
  m.cx.check_status(H5Fflush(m.file.get(), H5F_SCOPE_GLOBAL), "flush the file");
}

void H5mdWriter::sync() {
  flush();
  QuietErrors quiet;
  Impl& m = *impl_;
  if (!m.file.valid()) return;
  void* handle = nullptr;
  m.cx.check_status(H5Fget_vfd_handle(m.file.get(), H5P_DEFAULT, &handle), "get the file handle");
  if (handle) {
    const int fd = *static_cast<int*>(handle);
    if (::fsync(fd) != 0 && errno != EINVAL) {
      m.cx.fail(std::string("cannot fsync: ") + std::strerror(errno));
    }
  }
}

void H5mdWriter::close() {
  if (!impl_) return;
  QuietErrors quiet;
  Impl& m = *impl_;
  if (!m.file.valid()) return;
  m.elements.clear();
  m.angular_velocity.reset();
  m.frame_step.reset();
  m.frame_time.reset();
  m.observables.clear();
  m.observables_group.reset();
  // With H5F_CLOSE_SEMI a failure here means an object of the file was left open (a bug).
  const herr_t st = H5Fclose(m.file.release());
  m.cx.check_status(st, "close the file");
}

std::uint64_t H5mdWriter::frames() const {
  return impl_->nframes;
}

std::uint64_t H5mdWriter::samples(std::string_view observable) const {
  const auto it = impl_->observables.find(observable);
  return it == impl_->observables.end() ? 0 : it->second.n;
}

H5mdCounts H5mdWriter::counts() const {
  H5mdCounts c;
  c.frames = impl_->nframes;
  for (const auto& [name, o] : impl_->observables) c.observables[name] = o.n;
  return c;
}

void H5mdWriter::truncate(const H5mdCounts& c) {
  QuietErrors quiet;
  Impl& m = *impl_;
  const Context& cx = m.cx;
  if (!m.file.valid()) cx.fail("file is closed");
  // Check everything before changing anything.
  auto rows_of = [&](hid_t ds) { return dataset_dims(cx, ds).at(0); };
  const hsize_t have = std::min(rows_of(m.frame_step.get()), rows_of(m.frame_time.get()));
  for (const auto& e : m.elements) {
    if (!e.value.valid()) continue;  // an optional element the file predates
    if (rows_of(e.value.get()) < c.frames || have < c.frames) {
      cx.fail("holds " + std::to_string(std::min(have, rows_of(e.value.get()))) + " frames (" +
              e.name + "), the checkpoint expects " + std::to_string(c.frames) +
              " (the trajectory is older than the checkpoint)");
    }
  }
  if (m.angular_velocity.valid() && rows_of(m.angular_velocity.get()) < c.frames) {
    cx.fail("holds " + std::to_string(rows_of(m.angular_velocity.get())) +
            " frames (angular_velocity), the checkpoint expects " + std::to_string(c.frames));
  }
  for (const auto& [name, n] : c.observables) {
    if (n == 0) continue;
    const auto it = m.observables.find(name);
    if (it == m.observables.end()) {
      cx.fail("has no observable '" + name + "', the checkpoint expects " + std::to_string(n) +
              " samples of it");
    }
    const hsize_t hv = std::min({rows_of(it->second.step.get()), rows_of(it->second.time.get()),
                                 rows_of(it->second.value.get())});
    if (hv < n) {
      cx.fail("holds " + std::to_string(hv) + " samples of observable '" + name +
              "', the checkpoint expects " + std::to_string(n));
    }
  }
  shrink(cx, m.frame_step.get(), c.frames, "frame step");
  shrink(cx, m.frame_time.get(), c.frames, "frame time");
  for (const auto& e : m.elements) {
    if (e.value.valid()) shrink(cx, e.value.get(), c.frames, e.name);
  }
  if (m.angular_velocity.valid())
    shrink(cx, m.angular_velocity.get(), c.frames, "angular_velocity");
  m.nframes = c.frames;
  std::vector<std::string> remove;
  for (auto& [name, o] : m.observables) {
    const auto it = c.observables.find(name);
    const std::uint64_t keep = it == c.observables.end() ? 0 : it->second;
    if (keep == 0) {
      remove.push_back(name);
      continue;
    }
    shrink(cx, o.step.get(), keep, "observable " + name + " step");
    shrink(cx, o.time.get(), keep, "observable " + name + " time");
    shrink(cx, o.value.get(), keep, "observable " + name);
    o.n = keep;
  }
  for (const auto& name : remove) {
    m.observables.erase(m.observables.find(name));
    cx.check_status(H5Ldelete(m.observables_group.get(), name.c_str(), H5P_DEFAULT),
                    "remove observable " + name);
  }
  cx.check_status(H5Fflush(m.file.get(), H5F_SCOPE_GLOBAL), "flush the file");
}

void H5mdWriter::truncate_to_step(std::uint64_t step) {
  H5mdCounts c;
  {
    QuietErrors quiet;
    Impl& m = *impl_;
    if (!m.file.valid()) m.cx.fail("file is closed");
    c.frames = count_up_to(read_steps(m.cx, m.frame_step.get()), step);
    for (const auto& [name, o] : m.observables) {
      const hsize_t k = count_up_to(read_steps(m.cx, o.step.get()), step);
      if (k > 0) c.observables[name] = std::min<std::uint64_t>(k, o.n);
    }
    // Frame datasets may be shorter than the step dataset after an interrupted append.
    hsize_t shortest = c.frames;
    for (const auto& e : m.elements) {
      if (e.value.valid()) shortest = std::min(shortest, dataset_dims(m.cx, e.value.get()).at(0));
    }
    c.frames = shortest;
  }
  truncate(c);
}

namespace {

// A write that failed for lack of space (ENOSPC, EFBIG) can leave an HDF5 file shorter than the
// end-of-file address its superblock records: the superblock (at offset 0) was rewritten, the
// file could not be extended to the space HDF5 had allocated. HDF5 then refuses to open the
// file ("truncated file"), although everything written up to the last checkpoint was flushed
// and fsynced before it. Extend such a file with zeros to the recorded end (the missing tail only
// ever held data written after the last checkpoint, which a resume does not read; a structure
// pointing into it fails its signature check instead of reading zeros). Only superblocks of
// version 2 and 3 (the ones this writer creates, libver 1.8) at offset 0 with 8-byte addresses
// are recognised; anything else is left to HDF5 to judge. Returns whether the file was extended.
// The end-of-file address the superblock records, if the file has a superblock this writer
// creates; nullopt otherwise (then HDF5 alone judges the file).
std::optional<std::uint64_t> recorded_eof(const std::filesystem::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return std::nullopt;
  unsigned char sb[48];
  const std::size_t got = std::fread(sb, 1, sizeof sb, f);
  std::fclose(f);
  static constexpr unsigned char kSignature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  if (got < sizeof sb || std::memcmp(sb, kSignature, 8) != 0) return std::nullopt;
  if ((sb[8] != 2 && sb[8] != 3) || sb[9] != 8 || sb[10] != 8) return std::nullopt;
  auto address = [&](int at) {
    std::uint64_t v = 0;
    for (int k = 7; k >= 0; --k) v = (v << 8) | sb[at + k];
    return v;
  };
  if (address(12) != 0) return std::nullopt;  // base address
  const std::uint64_t eof = address(28);
  if (eof > (std::uint64_t{1} << 50)) return std::nullopt;
  return eof;
}

// Returns whether the file was extended.
bool extend_to_recorded_eof(const std::filesystem::path& path) {
  const std::optional<std::uint64_t> eof = recorded_eof(path);
  std::error_code ec;
  const std::uint64_t size = std::filesystem::file_size(path, ec);
  if (!eof || ec || *eof <= size) return false;
  std::filesystem::resize_file(path, *eof, ec);
  return !ec;
}

}  // namespace

H5mdWriter H5mdWriter::resume(const std::filesystem::path& path, std::size_t n_particles,
                              const H5mdCounts& c, std::uint64_t bytes_at_checkpoint) {
  const std::filesystem::path tmp = temporary_path_for(path);
  try {
    if (bytes_at_checkpoint > 0) {
      std::error_code ec;
      const std::uint64_t size = std::filesystem::file_size(path, ec);
      // Shorter than at the checkpoint and shorter than its own superblock says: cut off, damaged.
      // (A file closed cleanly since, e.g. after SIGINT, may be shorter too: HDF5 gives back
      // free space at its end on close, and then records the new end; that file is consistent.)
      const std::optional<std::uint64_t> eof = recorded_eof(path);
      if (!ec && size < bytes_at_checkpoint && eof && *eof > size) {
        throw H5mdError("h5md " + path.string() + ": the file is shorter (" + std::to_string(size) +
                        " bytes) than when the checkpoint was written (" +
                        std::to_string(bytes_at_checkpoint) + " bytes): truncated or damaged");
      }
      if (!ec) extend_to_recorded_eof(path);
    }
    H5mdWriter old = open_impl(path, n_particles, false);
    QuietErrors quiet;
    Impl& o = *old.impl_;
    const Context& cx = o.cx;
    const hid_t f = o.file.get();

    // Everything the checkpoint expects must be there.
    if (o.nframes < c.frames) {
      cx.fail("holds " + std::to_string(o.nframes) + " frames, the checkpoint expects " +
              std::to_string(c.frames) + " (the trajectory is older than the checkpoint)");
    }
    for (const auto& [name, n] : c.observables) {
      if (n == 0) continue;
      const auto it = o.observables.find(name);
      if (it == o.observables.end() || it->second.n < n) {
        cx.fail("holds " + std::to_string(it == o.observables.end() ? 0 : it->second.n) +
                " samples of observable '" + name + "', the checkpoint expects " +
                std::to_string(n));
      }
    }

    H5mdMetadata meta;
    {
      Handle author = open_group(cx, f, "/h5md/author");
      meta.author = read_attr_string(cx, author.get(), "name");
      Handle creator = open_group(cx, f, "/h5md/creator");
      meta.creator_version = read_attr_string(cx, creator.get(), "version");
      Handle params = open_group(cx, f, "/parameters");
      for (const auto& a : attribute_names(cx, params.get(), "/parameters")) {
        if (a == "config") {
          meta.config_toml = read_attr_string(cx, params.get(), a);
        } else if (a == "seed") {
          meta.seed = read_attr_u64(cx, params.get(), a);
        } else {
          meta.parameters.emplace_back(a, read_attr_string(cx, params.get(), a));
        }
      }
      Handle radius = open_dataset(cx, f, std::string(kParticles) + "/radius");
      std::vector<double> r(n_particles);
      cx.check_status(
          H5Dread(radius.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, r.data()),
          "read radius");
      meta.radius = r.at(0);
      // Mixtures: the per-grain diameters, masses and species labels.
      if (link_exists(f, std::string(kParticles) + "/diameter")) {
        auto read_all = [&](const char* name, hid_t type, auto& out) {
          Handle ds = open_dataset(cx, f, std::string(kParticles) + "/" + name);
          out.resize(n_particles);
          cx.check_status(H5Dread(ds.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()),
                          std::string("read ") + name);
        };
        read_all("diameter", H5T_NATIVE_DOUBLE, meta.diameter);
        read_all("mass", H5T_NATIVE_DOUBLE, meta.mass);
        read_all("species", H5T_NATIVE_INT32, meta.species);
      }
      meta.angular_velocity = o.angular_velocity.valid();
      meta.dimension = o.dimension;
    }

    H5mdWriter w(tmp, n_particles, meta);
    // Each frame copied a piece of grains at a time (no whole frame held: a resume holds its
    // engine already).
    constexpr std::size_t kRows = 16384;
    Snapshot s;                  // the frame's scalars
    Snapshot piece;              // a piece of its grains
    std::vector<double> r2, v2;  // 2-D files: the x, y columns of a piece
    std::vector<std::int32_t> i2;
    for (std::uint64_t k = 0; k < c.frames; ++k) {
      std::int64_t step = 0;
      double edges[9], offset = 0;
      read_rows(cx, o.frame_step.get(), H5T_NATIVE_INT64, k, 1, &step, "frame step");
      read_rows(cx, o.frame_time.get(), H5T_NATIVE_DOUBLE, k, 1, &s.time, "frame time");
      read_rows(cx, o.elements[3].value.get(), H5T_NATIVE_DOUBLE, k, 1, edges, "box edges");
      read_rows(cx, o.elements[4].value.get(), H5T_NATIVE_DOUBLE, k, 1, &offset,
                "lees_edwards offset");
      // Files written before the per-frame shear rate, stage and alpha: unknown (NaN, -1).
      H5mdFrameInfo info{-1, std::numeric_limits<double>::quiet_NaN()};
      s.shear_rate = std::numeric_limits<double>::quiet_NaN();
      if (o.elements[7].value.valid()) {
        read_rows(cx, o.elements[7].value.get(), H5T_NATIVE_DOUBLE, k, 1, &s.shear_rate,
                  "lees_edwards shear_rate");
      }
      if (o.elements[8].value.valid()) {
        read_rows(cx, o.elements[8].value.get(), H5T_NATIVE_INT32, k, 1, &info.stage, "stage");
      }
      if (o.elements[9].value.valid()) {
        read_rows(cx, o.elements[9].value.get(), H5T_NATIVE_DOUBLE, k, 1, &info.alpha, "alpha");
      }
      s.collisions = static_cast<std::uint64_t>(step);
      s.L = edges[0];
      s.offset = offset;
      const SnapshotPieces each = [&](SnapshotVisitor f) {
        for (std::size_t b = 0; b < n_particles; b += kRows) {
          const std::size_t m = std::min(n_particles, b + kRows) - b;
          piece.L = s.L;
          piece.offset = s.offset;
          piece.shear_rate = s.shear_rate;
          piece.time = s.time;
          piece.collisions = s.collisions;
          piece.r.resize(m);
          piece.v.resize(m);
          piece.image.resize(m);
          if (meta.angular_velocity) piece.omega.resize(m);
          if (o.dimension == 2) {
            // Read the x, y columns into the snapshot's 3-vectors (z = 0), which append_frame
            // packs back to the same values.
            r2.resize(2 * m);
            v2.resize(2 * m);
            i2.resize(2 * m);
            read_grains(cx, o.elements[0].value.get(), H5T_NATIVE_DOUBLE, k, b, m, r2.data(),
                        "position");
            read_grains(cx, o.elements[1].value.get(), H5T_NATIVE_DOUBLE, k, b, m, v2.data(),
                        "velocity");
            read_grains(cx, o.elements[2].value.get(), H5T_NATIVE_INT32, k, b, m, i2.data(),
                        "image");
            for (std::size_t i = 0; i < m; ++i) {
              piece.r[i] = Vec3{r2[2 * i], r2[2 * i + 1], 0.0};
              piece.v[i] = Vec3{v2[2 * i], v2[2 * i + 1], 0.0};
              piece.image[i] = {i2[2 * i], i2[2 * i + 1], 0};
            }
          } else {
            read_grains(cx, o.elements[0].value.get(), H5T_NATIVE_DOUBLE, k, b, m, piece.r.data(),
                        "position");
            read_grains(cx, o.elements[1].value.get(), H5T_NATIVE_DOUBLE, k, b, m, piece.v.data(),
                        "velocity");
            read_grains(cx, o.elements[2].value.get(), H5T_NATIVE_INT32, k, b, m,
                        piece.image.data(), "image");
          }
          if (meta.angular_velocity) {
            read_grains(cx, o.angular_velocity.get(), H5T_NATIVE_DOUBLE, k, b, m,
                        piece.omega.data(), "angular_velocity");
          }
          f(piece);
        }
      };
      w.append_frame(each, info);
    }
    for (const auto& [name, n] : c.observables) {
      if (n == 0) continue;
      const Impl::Observable& src = o.observables.find(name)->second;
      const std::size_t width = std::max<std::size_t>(src.dim, 1);
      std::vector<std::int64_t> steps(n);
      std::vector<double> times(n), values(n * width);
      read_rows(cx, src.step.get(), H5T_NATIVE_INT64, 0, n, steps.data(), name + " step");
      read_rows(cx, src.time.get(), H5T_NATIVE_DOUBLE, 0, n, times.data(), name + " time");
      read_rows(cx, src.value.get(), H5T_NATIVE_DOUBLE, 0, n, values.data(), name);
      Impl& m = *w.impl_;
      Impl::Observable& dst = m.observable(name, src.dim);
      append_rows(m.cx, dst.step.get(), H5T_NATIVE_INT64, 0, n, steps.data(), name + " step");
      append_rows(m.cx, dst.time.get(), H5T_NATIVE_DOUBLE, 0, n, times.data(), name + " time");
      append_rows(m.cx, dst.value.get(), H5T_NATIVE_DOUBLE, 0, n, values.data(), name);
      dst.n = n;
    }
    w.sync();
    w.close();
    old.close();
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    throw H5mdError("h5md " + path.string() + ": cannot rename " + tmp.string() +
                    " over it: " + std::strerror(errno));
  }
  fsync_directory(path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path());
  return open_existing(path, n_particles);
}

const std::filesystem::path& H5mdWriter::path() const {
  return impl_->path;
}
std::size_t H5mdWriter::particles() const {
  return impl_->n;
}

// ---------------------------------------------------------------------------------------------
// A frame as a starting state (system.init_file)

namespace {

// Row `row` of the [F][N][k] dataset at `name` (k = `width` values per grain).
template <class T>
std::vector<T> read_frame_row(const Context& cx, hid_t file, const std::string& name, hid_t mem,
                              hsize_t row, std::size_t n, std::size_t width) {
  Handle ds = open_dataset(cx, file, name);
  const auto d = dataset_dims(cx, ds.get());
  if (d.size() != 3 || d[1] != n || d[2] != width || d[0] <= row) {
    cx.fail(name + " does not have the shape [" + std::to_string(row + 1) + "+][" +
            std::to_string(n) + "][" + std::to_string(width) + "]");
  }
  std::vector<T> out(n * width);
  read_rows(cx, ds.get(), mem, row, 1, out.data(), name);
  return out;
}

// The [F] or [F][1] dataset at `name`, entry `row`.
template <class T>
T read_frame_scalar(const Context& cx, hid_t file, const std::string& name, hid_t mem,
                    hsize_t row) {
  Handle ds = open_dataset(cx, file, name);
  const auto d = dataset_dims(cx, ds.get());
  if (d.empty() || d.size() > 2 || (d.size() == 2 && d[1] != 1) || d[0] <= row) {
    cx.fail(name + " does not have one entry per frame");
  }
  T v{};
  read_rows(cx, ds.get(), mem, row, 1, &v, name);
  return v;
}

// A time-independent [N] dataset (radius, mass, species), empty if the file has none.
template <class T>
std::vector<T> read_per_grain(const Context& cx, hid_t file, const std::string& name, hid_t mem,
                              std::size_t n) {
  if (!link_exists(file, name)) return {};
  Handle ds = open_dataset(cx, file, name);
  const auto d = dataset_dims(cx, ds.get());
  if (d.size() != 1 || d[0] != n) cx.fail(name + " does not have one entry per grain");
  std::vector<T> out(n);
  cx.check_status(H5Dread(ds.get(), mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()),
                  "read " + name);
  return out;
}

std::vector<Vec3> to_vec3(const std::vector<double>& packed, std::size_t width) {
  std::vector<Vec3> out(packed.size() / width);
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = {packed[i * width], packed[i * width + 1], width == 3 ? packed[i * width + 2] : 0.0};
  }
  return out;
}

}  // namespace

bool is_hdf5_file(const std::filesystem::path& path) {
  // The library's own test: it also finds the signature after a user block (at 512, 1024, ...).
  QuietErrors quiet;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return false;
  const htri_t is = H5Fis_hdf5(path.c_str());
  if (is < 0) H5Eclear2(H5E_DEFAULT);
  return is > 0;
}

XyzFrame read_h5md_frame(const std::filesystem::path& path, int dimension) {
  QuietErrors quiet;
  const Context cx{path.string()};
  if (!std::filesystem::exists(path)) cx.fail("cannot open the file: it does not exist");
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    cx.fail("not an HDF5 file (or damaged beyond repair)");
  }
  Handle fapl = file_access_plist(cx);
  Handle file{cx.check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()), "open the file"),
              H5Fclose};
  const hid_t f = file.get();
  const std::string P = kParticles;
  for (const std::string& required :
       {P + "/position/value", P + "/velocity/value", P + "/box/edges/value",
        std::string(kFrameStep), std::string(kFrameTime)}) {
    if (!link_exists(f, required)) {
      cx.fail("has no " + required + " (an H5MD trajectory as granshear writes it is needed)");
    }
  }
  Handle pos = open_dataset(cx, f, P + "/position/value");
  const auto pd = dataset_dims(cx, pos.get());
  if (pd.size() != 3 || (pd[2] != 2 && pd[2] != 3)) {
    cx.fail("position/value does not have shape [frame][N][3] or [frame][N][2]");
  }
  const auto width = static_cast<std::size_t>(pd[2]);
  if (static_cast<int>(width) != dimension) {
    cx.fail("holds " + std::to_string(width) +
            "-D frames, but the run has system.dimension = " + std::to_string(dimension));
  }
  if (pd[0] == 0) cx.fail("has no frames");
  const hsize_t row = pd[0] - 1;
  const auto n = static_cast<std::size_t>(pd[1]);

  XyzFrame out;
  Snapshot& s = out.snapshot;
  s.r = to_vec3(
      read_frame_row<double>(cx, f, P + "/position/value", H5T_NATIVE_DOUBLE, row, n, width),
      width);
  s.v = to_vec3(
      read_frame_row<double>(cx, f, P + "/velocity/value", H5T_NATIVE_DOUBLE, row, n, width),
      width);
  s.image.assign(n, {0, 0, 0});
  if (link_exists(f, P + "/image/value")) {
    const auto im =
        read_frame_row<std::int32_t>(cx, f, P + "/image/value", H5T_NATIVE_INT32, row, n, width);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t k = 0; k < width; ++k) s.image[i][k] = im[i * width + k];
    }
  }
  // The cell: rows (L, 0[, 0]), (offset, L[, 0])[, (0, 0, L)].
  const auto e =
      read_frame_row<double>(cx, f, P + "/box/edges/value", H5T_NATIVE_DOUBLE, row, width, width);
  s.L = e[0];
  bool cubic = s.L > 0 && std::isfinite(s.L) && e[width + 1] == s.L;
  for (std::size_t a = 0; a < width; ++a) {
    for (std::size_t b = 0; b < width; ++b) {
      if (a != b && !(a == 1 && b == 0)) cubic = cubic && e[a * width + b] == 0;
    }
    cubic = cubic && e[a * width + a] == s.L;
  }
  if (!cubic) {
    cx.fail("box/edges of the last frame is not a " + std::string(width == 3 ? "cube" : "square") +
            " of side L sheared along x by y");
  }
  s.offset = e[width];
  if (link_exists(f, P + "/lees_edwards/offset/value")) {
    s.offset =
        read_frame_scalar<double>(cx, f, P + "/lees_edwards/offset/value", H5T_NATIVE_DOUBLE, row);
  }
  if (link_exists(f, P + "/lees_edwards/shear_rate/value")) {
    s.shear_rate = read_frame_scalar<double>(cx, f, P + "/lees_edwards/shear_rate/value",
                                             H5T_NATIVE_DOUBLE, row);
  }
  const auto step = read_frame_scalar<std::int64_t>(cx, f, kFrameStep, H5T_NATIVE_INT64, row);
  if (step < 0) cx.fail("position/step of the last frame is negative");
  s.collisions = static_cast<std::uint64_t>(step);
  s.time = read_frame_scalar<double>(cx, f, kFrameTime, H5T_NATIVE_DOUBLE, row);
  if (width == 3 && link_exists(f, P + "/angular_velocity/value")) {
    s.omega = to_vec3(
        read_frame_row<double>(cx, f, P + "/angular_velocity/value", H5T_NATIVE_DOUBLE, row, n, 3),
        3);
  }
  out.radius = read_per_grain<double>(cx, f, P + "/radius", H5T_NATIVE_DOUBLE, n);
  out.mass = read_per_grain<double>(cx, f, P + "/mass", H5T_NATIVE_DOUBLE, n);
  if (link_exists(f, P + "/diameter")) {  // a mixture's file: its species are labels
    out.species_index = read_per_grain<std::int32_t>(cx, f, P + "/species", H5T_NATIVE_INT32, n);
  }
  out.info = {{"Time", format_g17(s.time)}, {"Collisions", std::to_string(s.collisions)}};
  return out;
}

}  // namespace granshear::io
