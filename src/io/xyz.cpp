#include "io/xyz.hpp"

#include <array>
#include <cmath>
#include <cstdlib>
#include <iterator>
#include <set>

#include "core/lees_edwards.hpp"
#include "io/atomic_file.hpp"
#include "io/number_format.hpp"

namespace granshear::io {
namespace {

const std::set<std::string, std::less<>> kReservedKeys = {
    "Lattice",    "Origin",    "Properties",        "Time",
    "Collisions", "ShearRate", "LeesEdwardsOffset", "pbc"};

bool valid_key(std::string_view k) {
  if (k.empty()) return false;
  auto alpha = [](char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_'; };
  auto digit = [](char c) { return c >= '0' && c <= '9'; };
  if (!alpha(k.front())) return false;
  for (char c : k) {
    if (!alpha(c) && !digit(c) && c != '-') return false;
  }
  return true;
}

void append_value(std::string& out, std::string_view v) {
  const bool plain = !v.empty() && v.find_first_of(" \t\"'=\\{}\n\r") == std::string_view::npos;
  if (plain) {
    out.append(v);
    return;
  }
  out.push_back('"');
  for (char c : v) {
    if (c == '\n' || c == '\r') c = ' ';  // the comment line must stay one line
    if (c == '"' || c == '\\') out.push_back('\\');
    out.push_back(c);
  }
  out.push_back('"');
}

void check_snapshot(const Snapshot& s) {
  if (!(s.L > 0) || !std::isfinite(s.L)) {
    throw XyzError("xyz: cannot write a snapshot with box side L = " + format_shortest(s.L));
  }
  if (s.v.size() != s.r.size()) {
    throw XyzError("xyz: snapshot has " + std::to_string(s.r.size()) + " positions but " +
                   std::to_string(s.v.size()) + " velocities");
  }
  if ((!s.diameter.empty() && s.diameter.size() != s.r.size()) ||
      (!s.mass.empty() && s.mass.size() != s.r.size()) ||
      (!s.species.empty() && s.species.size() != s.r.size())) {
    throw XyzError("xyz: snapshot has " + std::to_string(s.r.size()) +
                   " positions but not as many diameters, masses or species labels");
  }
  if (!s.omega.empty() && s.omega.size() != s.r.size()) {
    throw XyzError("xyz: snapshot has " + std::to_string(s.r.size()) + " positions but " +
                   std::to_string(s.omega.size()) + " angular velocities");
  }
}

// count: the number of grains (that of s unless s is the first piece of a snapshot in pieces).
std::string header(const Snapshot& s, const XyzInfo& extra, int dimension, std::size_t count) {
  const double L = s.L, d = s.offset;
  const Vec3 a1{L, 0, 0}, a2{d, L, 0}, a3{0, 0, L};
  // Cell centred on 0; the reader recomputes the centre with the same expression.
  const Vec3 origin{-0.5 * (a1.x + a2.x + a3.x), -0.5 * (a1.y + a2.y + a3.y),
                    -0.5 * (a1.z + a2.z + a3.z)};
  std::string h;
  append_int(h, count);
  h += "\nLattice=\"";
  const std::array<double, 9> lattice{a1.x, a1.y, a1.z, a2.x, a2.y, a2.z, a3.x, a3.y, a3.z};
  for (std::size_t i = 0; i < 9; ++i) {
    if (i) h.push_back(' ');
    append_g17(h, lattice[i]);
  }
  h += "\" Origin=\"";
  for (int a = 0; a < 3; ++a) {
    if (a) h.push_back(' ');
    append_g17(h, origin[a]);
  }
  // Rough spheres also carry their angular velocities (omega:R:3, after radius); mixtures each
  // grain's mass (masses:R:1, the name of ASE's per-atom masses) and, with species labels, the
  // label (species_index:I:1).
  h += "\" Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1";
  if (!s.omega.empty()) h += ":omega:R:3";
  if (!s.mass.empty()) h += ":masses:R:1";
  if (!s.species.empty()) h += ":species_index:I:1";
  h += " Time=";
  append_g17(h, s.time);
  h += " Collisions=";
  append_int(h, s.collisions);
  h += " ShearRate=";
  append_g17(h, s.shear_rate);
  h += " LeesEdwardsOffset=";
  append_g17(h, s.offset);
  h += dimension == 2 ? " pbc=\"T T F\"" : " pbc=\"T T T\"";
  for (const auto& [k, v] : extra) {
    if (!valid_key(k)) throw XyzError("xyz: invalid comment-line key '" + k + "'");
    if (kReservedKeys.count(k)) {
      throw XyzError("xyz: comment-line key '" + k + "' is reserved (written by granshear)");
    }
    h.push_back(' ');
    h += k;
    h.push_back('=');
    append_value(h, v);
  }
  h.push_back('\n');
  return h;
}

// The chemical symbol of mixture species k (atomic number k + 1: H, He, Li, ...), so that ASE,
// which needs chemical symbols, reads the file; "X" (ASE's dummy atom) beyond the table.
constexpr const char* kElements[] = {
    "H",  "He", "Li", "Be", "B",  "C",  "N",  "O",  "F",  "Ne", "Na", "Mg", "Al", "Si", "P",
    "S",  "Cl", "Ar", "K",  "Ca", "Sc", "Ti", "V",  "Cr", "Mn", "Fe", "Co", "Ni", "Cu", "Zn",
    "Ga", "Ge", "As", "Se", "Br", "Kr", "Rb", "Sr", "Y",  "Zr", "Nb", "Mo", "Tc", "Ru", "Rh",
    "Pd", "Ag", "Cd", "In", "Sn", "Sb", "Te", "I",  "Xe", "Cs", "Ba", "La", "Ce", "Pr", "Nd",
    "Pm", "Sm", "Eu", "Gd", "Tb", "Dy", "Ho", "Er", "Tm", "Yb", "Lu", "Hf", "Ta", "W",  "Re",
    "Os", "Ir", "Pt", "Au", "Hg", "Tl", "Pb", "Bi", "Po", "At", "Rn", "Fr", "Ra", "Ac", "Th",
    "Pa", "U",  "Np", "Pu", "Am", "Cm", "Bk", "Cf", "Es", "Fm", "Md", "No", "Lr", "Rf", "Db",
    "Sg", "Bh", "Hs", "Mt", "Ds", "Rg", "Cn", "Nh", "Fl", "Mc", "Lv", "Ts", "Og"};

void append_particle(std::string& out, const Snapshot& s, std::size_t i, const std::string& sp,
                     double radius) {
  // Mixtures (docs/mixtures.md): each grain's own radius, mass and species (the species
  // column a chemical symbol, the label itself in species_index).
  if (!s.diameter.empty()) radius = 0.5 * s.diameter[i];
  if (!s.species.empty() && s.species[i] >= 0) {
    const auto k = static_cast<std::size_t>(s.species[i]);
    out += k < std::size(kElements) ? kElements[k] : "X";
  } else {
    out += sp;
  }
  const Vec3& r = s.r[i];
  const Vec3& v = s.v[i];
  for (double x : {r.x, r.y, r.z, v.x, v.y, v.z, radius}) {
    out.push_back(' ');
    append_g17(out, x);
  }
  if (!s.omega.empty()) {
    const Vec3& w = s.omega[i];
    for (double x : {w.x, w.y, w.z}) {
      out.push_back(' ');
      append_g17(out, x);
    }
  }
  if (!s.mass.empty()) {
    out.push_back(' ');
    append_g17(out, s.mass[i]);
  }
  if (!s.species.empty()) {
    out.push_back(' ');
    if (s.species[i] < 0) out.push_back('-');
    append_int(out, static_cast<std::uint64_t>(std::abs(static_cast<std::int64_t>(s.species[i]))));
  }
  out.push_back('\n');
}

void check_options(const XyzOptions& opt) {
  if (opt.species.empty() || opt.species.find_first_of(" \t\n\r") != std::string::npos) {
    throw XyzError("xyz: species name '" + opt.species + "' must be one word");
  }
  if (opt.dimension != 2 && opt.dimension != 3) {
    throw XyzError("xyz: dimension must be 2 or 3, got " + std::to_string(opt.dimension));
  }
}

// ---------------------------------------------------------------------------------------------
// Reading

struct Reader {
  std::string_view text;
  std::string source;
  std::size_t pos = 0;
  std::size_t line = 0;

  bool next_line(std::string_view& out) {
    if (pos >= text.size()) return false;
    const std::size_t e = text.find('\n', pos);
    const std::size_t end = e == std::string_view::npos ? text.size() : e;
    out = text.substr(pos, end - pos);
    if (!out.empty() && out.back() == '\r') out.remove_suffix(1);
    pos = e == std::string_view::npos ? text.size() : e + 1;
    ++line;
    return true;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw XyzError("xyz " + source + ":" + std::to_string(line) + ": " + what);
  }
};

std::vector<std::string_view> split_ws(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    if (i >= s.size()) break;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t') ++j;
    out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

// key=value pairs of an extended XYZ comment line. Values may be "quoted" (backslash escapes),
// {braced} or bare; a key without '=' is a flag with value "T".
std::vector<std::pair<std::string, std::string>> parse_comment(std::string_view s,
                                                               const Reader& rd) {
  std::vector<std::pair<std::string, std::string>> out;
  std::size_t i = 0;
  auto ws = [&](char c) { return c == ' ' || c == '\t'; };
  while (i < s.size()) {
    while (i < s.size() && ws(s[i])) ++i;
    if (i >= s.size()) break;
    std::size_t k = i;
    while (k < s.size() && !ws(s[k]) && s[k] != '=') ++k;
    std::string key(s.substr(i, k - i));
    i = k;
    while (i < s.size() && ws(s[i])) ++i;
    if (i >= s.size() || s[i] != '=') {
      out.emplace_back(std::move(key), "T");
      continue;
    }
    ++i;  // '='
    while (i < s.size() && ws(s[i])) ++i;
    std::string value;
    if (i < s.size() && (s[i] == '"' || s[i] == '\'')) {
      const char q = s[i++];
      bool closed = false;
      while (i < s.size()) {
        char c = s[i++];
        if (c == '\\' && i < s.size()) {
          value.push_back(s[i++]);
          continue;
        }
        if (c == q) {
          closed = true;
          break;
        }
        value.push_back(c);
      }
      if (!closed) rd.fail("unterminated quoted value of key '" + key + "' on the comment line");
    } else if (i < s.size() && s[i] == '{') {
      const std::size_t e = s.find('}', i);
      if (e == std::string_view::npos) {
        rd.fail("unterminated {...} value of key '" + key + "' on the comment line");
      }
      value = std::string(s.substr(i + 1, e - i - 1));
      i = e + 1;
    } else {
      std::size_t e = i;
      while (e < s.size() && !ws(s[e])) ++e;
      value = std::string(s.substr(i, e - i));
      i = e;
    }
    out.emplace_back(std::move(key), std::move(value));
  }
  return out;
}

struct Column {
  std::string name;
  char type = 'R';
  int count = 1;
  int first = 0;  // index of the first token of this property on an atom line
};

std::vector<Column> parse_properties(const std::string& spec, const Reader& rd) {
  std::vector<std::string> parts;
  std::size_t i = 0;
  while (true) {
    const std::size_t e = spec.find(':', i);
    parts.emplace_back(spec.substr(i, e == std::string::npos ? std::string::npos : e - i));
    if (e == std::string::npos) break;
    i = e + 1;
  }
  if (parts.size() % 3 != 0) {
    rd.fail("Properties=" + spec + " is malformed: expected name:type:count triples");
  }
  std::vector<Column> cols;
  int first = 0;
  for (std::size_t p = 0; p < parts.size(); p += 3) {
    Column c;
    c.name = parts[p];
    const std::string& t = parts[p + 1];
    if (t.size() != 1 || std::string_view("SRIL").find(t[0]) == std::string_view::npos) {
      rd.fail("Properties=" + spec + ": type '" + t + "' of '" + c.name +
              "' is not one of S, R, I, L");
    }
    c.type = t[0];
    const auto n = parse_int<int>(parts[p + 2]);
    if (!n || *n < 1 || *n > 1000) {
      rd.fail("Properties=" + spec + ": count '" + parts[p + 2] + "' of '" + c.name +
              "' is not a positive integer");
    }
    c.count = *n;
    c.first = first;
    first += c.count;
    cols.push_back(std::move(c));
  }
  return cols;
}

const Column* find_column(const std::vector<Column>& cols,
                          std::initializer_list<std::string_view> names) {
  for (std::string_view n : names) {
    for (const Column& c : cols) {
      if (c.name == n) return &c;
    }
  }
  return nullptr;
}

double parse_number(const std::string& value, const std::string& key, const Reader& rd) {
  const auto v = parse_double(value);
  if (!v || !std::isfinite(*v)) {
    rd.fail("comment-line key " + key + "=" + value + " is not a finite number");
  }
  return *v;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

std::string format_xyz(const Snapshot& s, const XyzInfo& extra, const XyzOptions& opt) {
  check_snapshot(s);
  check_options(opt);
  std::string out = header(s, extra, opt.dimension, s.size());
  out.reserve(out.size() + s.size() * 150);
  for (std::size_t i = 0; i < s.size(); ++i) append_particle(out, s, i, opt.species, opt.radius);
  return out;
}

void write_xyz(const std::filesystem::path& path, const Snapshot& s, const XyzInfo& extra,
               const XyzOptions& opt) {
  check_snapshot(s);
  check_options(opt);
  AtomicFileWriter w(path);
  w.write(header(s, extra, opt.dimension, s.size()));
  std::string chunk;
  chunk.reserve(1 << 20);
  for (std::size_t i = 0; i < s.size(); ++i) {
    append_particle(chunk, s, i, opt.species, opt.radius);
    if (chunk.size() > (1 << 20) - 512) {
      w.write(chunk);
      chunk.clear();
    }
  }
  w.write(chunk);
  w.commit();
}

void write_xyz(const std::filesystem::path& path, std::size_t count, const SnapshotPieces& each,
               const XyzInfo& extra, const XyzOptions& opt) {
  check_options(opt);
  AtomicFileWriter w(path);
  std::string chunk;
  chunk.reserve(1 << 20);
  std::size_t rows = 0;
  bool first = true;
  each([&](const Snapshot& s) {
    check_snapshot(s);
    if (first) w.write(header(s, extra, opt.dimension, count));
    first = false;
    for (std::size_t i = 0; i < s.size(); ++i) {
      append_particle(chunk, s, i, opt.species, opt.radius);
      if (chunk.size() > (1 << 20) - 512) {
        w.write(chunk);
        chunk.clear();
      }
    }
    rows += s.size();
  });
  if (rows != count) {
    throw XyzError("xyz: " + std::to_string(rows) + " grains given for a snapshot of " +
                   std::to_string(count));
  }
  w.write(chunk);
  w.commit();
}

const std::string* XyzFrame::find(std::string_view key) const {
  for (const auto& [k, v] : info) {
    if (k == key) return &v;
  }
  return nullptr;
}

XyzFrame parse_xyz_frame(std::string_view text, std::string_view source, int dimension) {
  if (dimension != 2 && dimension != 3) {
    throw XyzError("xyz: dimension must be 2 or 3, got " + std::to_string(dimension));
  }
  Reader rd{text, std::string(source)};
  std::string_view line;
  if (!rd.next_line(line)) {
    rd.line = 1;
    rd.fail("empty file (expected the number of particles on line 1)");
  }
  const auto count_tokens = split_ws(line);
  std::optional<long long> n_opt;
  if (count_tokens.size() == 1) n_opt = parse_int<long long>(count_tokens[0]);
  if (!n_opt || *n_opt <= 0) {
    rd.fail("expected the number of particles (a positive integer) on line 1, found '" +
            std::string(line) + "'");
  }
  const std::size_t n = static_cast<std::size_t>(*n_opt);
  if (!rd.next_line(line)) rd.fail("file ends after line 1 (expected the comment line)");

  XyzFrame f;
  f.info = parse_comment(line, rd);
  const std::string* lattice_text = f.find("Lattice");
  if (!lattice_text) {
    rd.fail(
        "no Lattice=\"...\" on the comment line: the box is unknown (granshear needs a "
        "periodic cubic cell)");
  }
  const auto lt = split_ws(*lattice_text);
  std::array<double, 9> lat{};
  if (lt.size() != 9) {
    rd.fail("Lattice=\"" + *lattice_text + "\" must hold 9 numbers (three cell vectors)");
  }
  for (int i = 0; i < 9; ++i) {
    const auto v = parse_double(lt[i]);
    if (!v || !std::isfinite(*v)) {
      rd.fail("Lattice=\"" + *lattice_text + "\": '" + std::string(lt[i]) + "' is not a number");
    }
    lat[i] = *v;
  }
  const double L = lat[0];
  auto close = [&](double a, double b) { return std::abs(a - b) <= 1e-12 * std::abs(L); };
  if (!(L > 0) || lat[1] != 0 || lat[2] != 0 || !close(lat[4], L) || lat[5] != 0 || lat[6] != 0 ||
      lat[7] != 0 || !close(lat[8], L)) {
    rd.fail("Lattice=\"" + *lattice_text +
            "\" is not a cube of side L, optionally sheared along x (expected \"L 0 0 offset L "
            "0 0 0 L\")");
  }
  Snapshot& s = f.snapshot;
  s.L = L;
  s.offset = lat[3];
  if (const auto* v = f.find("LeesEdwardsOffset"))
    s.offset = parse_number(*v, "LeesEdwardsOffset", rd);
  if (const auto* v = f.find("ShearRate")) s.shear_rate = parse_number(*v, "ShearRate", rd);
  if (const auto* v = f.find("Time")) s.time = parse_number(*v, "Time", rd);
  if (const auto* v = f.find("Collisions")) {
    const auto c = parse_int<std::uint64_t>(*v);
    if (!c) rd.fail("comment-line key Collisions=" + *v + " is not a non-negative integer");
    s.collisions = *c;
  }
  if (const auto* v = f.find("pbc")) {
    const auto p = split_ws(*v);
    for (std::size_t k = 0; k < p.size(); ++k) {
      const auto t = p[k];
      const bool on = t == "T" || t == "t" || t == "True" || t == "true" || t == "1";
      // Hard disks (dimension 2): z may be non-periodic (granshear writes pbc="T T F").
      if (!on && !(dimension == 2 && k == 2)) {
        rd.fail("pbc=\"" + *v + "\": granshear needs a periodic cell in all three directions" +
                std::string(dimension == 2 ? " (hard disks: in x and y)" : ""));
      }
    }
  }
  Vec3 origin{0, 0, 0};
  if (const auto* v = f.find("Origin")) {
    const auto ot = split_ws(*v);
    if (ot.size() != 3) rd.fail("Origin=\"" + *v + "\" must hold 3 numbers");
    for (int a = 0; a < 3; ++a) {
      const auto x = parse_double(ot[a]);
      if (!x || !std::isfinite(*x)) rd.fail("Origin=\"" + *v + "\" must hold 3 numbers");
      origin[a] = *x;
    }
  }

  const std::string* props = f.find("Properties");
  const std::string default_props = "species:S:1:pos:R:3";
  const auto cols = parse_properties(props ? *props : default_props, rd);
  const Column* pos = find_column(cols, {"pos", "positions"});
  if (!pos || pos->type != 'R' || pos->count != 3) {
    rd.fail("Properties has no pos:R:3 column (the positions)");
  }
  const Column* vel = find_column(cols, {"velo", "velocities", "vel", "momenta"});
  if (!vel || vel->type != 'R' || vel->count != 3) {
    rd.fail(
        "Properties has no velo:R:3 column (the velocities; granshear needs them to start "
        "from a state)");
  }
  const Column* img = find_column(cols, {"image", "images"});
  if (img && (img->type != 'I' || img->count != 3)) img = nullptr;
  const Column* rad = find_column(cols, {"radius", "radii"});
  if (rad && (rad->type != 'R' || rad->count != 1)) rad = nullptr;
  const Column* spc = find_column(cols, {"species"});
  if (spc && (spc->type != 'S' || spc->count != 1)) spc = nullptr;
  const Column* ang = find_column(cols, {"omega", "angular_velocity", "angular_velocities"});
  if (ang && (ang->type != 'R' || ang->count != 3)) ang = nullptr;
  const Column* mas = find_column(cols, {"masses", "mass"});
  if (mas && (mas->type != 'R' || mas->count != 1)) mas = nullptr;
  const Column* sid = find_column(cols, {"species_index"});
  if (sid && (sid->type != 'I' || sid->count != 1)) sid = nullptr;
  const std::size_t ntok = static_cast<std::size_t>(cols.back().first + cols.back().count);

  // Every particle line holds at least 2 * ntok - 1 bytes: refuse a count the file cannot hold
  // before allocating for it.
  const std::size_t remaining = text.size() - std::min(text.size(), rd.pos);
  if (n > remaining / (2 * ntok - 1) + 1) {
    rd.fail("line 1 announces " + std::to_string(n) +
            " particles, but the file is too short to "
            "hold them (truncated?)");
  }
  s.r.resize(n);
  s.v.resize(n);
  s.image.assign(n, {0, 0, 0});
  if (rad) f.radius.resize(n);
  if (spc) f.species.resize(n);
  if (ang) s.omega.resize(n);
  if (mas) f.mass.resize(n);
  if (sid) f.species_index.resize(n);
  std::vector<std::string_view> tok;
  for (std::size_t i = 0; i < n; ++i) {
    if (!rd.next_line(line)) {
      rd.fail("file ends after " + std::to_string(i) + " of " + std::to_string(n) +
              " particle lines (truncated?)");
    }
    tok = split_ws(line);
    if (tok.size() != ntok) {
      rd.fail("particle " + std::to_string(i) + ": expected " + std::to_string(ntok) +
              " columns (" + (props ? *props : default_props) + "), found " +
              std::to_string(tok.size()));
    }
    auto num = [&](const Column* c, int k) {
      const auto v = parse_double(tok[c->first + k]);
      if (!v || !std::isfinite(*v)) {
        rd.fail("particle " + std::to_string(i) + ": " + c->name + " component " +
                std::to_string(k) + " '" + std::string(tok[c->first + k]) +
                "' is not a finite number");
      }
      return *v;
    };
    for (int k = 0; k < 3; ++k) {
      s.r[i][k] = num(pos, k);
      s.v[i][k] = num(vel, k);
    }
    if (img) {
      for (int k = 0; k < 3; ++k) {
        const auto v = parse_int<std::int32_t>(tok[img->first + k]);
        if (!v) rd.fail("particle " + std::to_string(i) + ": image is not an integer");
        s.image[i][k] = *v;
      }
    }
    if (rad) f.radius[i] = num(rad, 0);
    if (mas) f.mass[i] = num(mas, 0);
    if (sid) {
      const auto v = parse_int<std::int32_t>(tok[sid->first]);
      if (!v) rd.fail("particle " + std::to_string(i) + ": species_index is not an integer");
      f.species_index[i] = *v;
    }
    if (ang) {
      for (int k = 0; k < 3; ++k) s.omega[i][k] = num(ang, k);
    }
    if (spc) f.species[i] = std::string(tok[spc->first]);
  }

  // Centre the cell on 0 (ours already is: Origin = -(a1 + a2 + a3) / 2) and wrap grains into
  // the primary cell [-L/2, L/2)^3 with the Lees-Edwards rule.
  // Hard disks: the plane z = 0 stays where it is (no Origin or any Origin z).
  const Vec3 centre{origin.x + 0.5 * (lat[0] + lat[3] + lat[6]),
                    origin.y + 0.5 * (lat[1] + lat[4] + lat[7]),
                    dimension == 2 ? 0.0 : origin.z + 0.5 * (lat[2] + lat[5] + lat[8])};
  const bool shift = !(centre == Vec3{0, 0, 0});
  LeesEdwards le;
  le.L = L;
  le.shear_rate = s.shear_rate;
  // The offset only matters modulo L (x is periodic); reduced, a crossing of y = +-L/2 moves x
  // by less than L, so that the image counters below stay small.
  const double gamma = std::fmod(s.offset, L) / L;
  const double half = 0.5 * L;
  // Beyond this the image counters (int32) could not hold the boxes crossed (found by fuzzing).
  const double far = 1e6 * L;
  for (std::size_t i = 0; i < n; ++i) {
    Vec3& r = s.r[i];
    if (dimension == 2 && (r.z != 0 || s.v[i].z != 0)) {
      rd.line = 2 + i + 1;
      rd.fail("particle " + std::to_string(i) + " has z = " + format_shortest(r.z) +
              ", v_z = " + format_shortest(s.v[i].z) +
              ": hard disks (dimension = 2) lie in the plane z = 0 with v_z = 0");
    }
    if (shift) r -= centre;
    if (!(std::abs(r.x) <= far && std::abs(r.y) <= far && std::abs(r.z) <= far)) {
      rd.line = 2 + i + 1;
      rd.fail("particle " + std::to_string(i) +
              " lies more than 10^6 box lengths outside the cell");
    }
    for (int pass = 0; pass < 4; ++pass) {
      const bool inside =
          r.x >= -half && r.x < half && r.y >= -half && r.y < half && r.z >= -half && r.z < half;
      if (inside) break;
      if (pass == 3) {
        rd.line = 2 + i + 1;
        rd.fail("particle " + std::to_string(i) + " lies more than a box length outside the cell");
      }
      wrap_into_cell(r, s.v[i], le, gamma, &s.image[i]);
    }
  }
  return f;
}

XyzFrame read_xyz_frame(const std::filesystem::path& path, int dimension) {
  std::string text;
  try {
    text = read_file(path);
  } catch (const IoError& e) {
    throw XyzError(std::string("xyz: ") + e.what());
  }
  return parse_xyz_frame(text, path.string(), dimension);
}

Snapshot read_xyz(const std::filesystem::path& path) {
  return read_xyz_frame(path).snapshot;
}

}  // namespace granshear::io
