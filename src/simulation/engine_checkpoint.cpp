#include "simulation/engine_checkpoint.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <stdexcept>
#include <type_traits>

namespace granshear::simulation {

namespace {

// The engine's scalar state, one section (its arrays go in their own sections).
struct EngineScalars {
  LeesEdwards le;
  double t_now = 0, t_base = 0, sigma = 1;
  Accumulators acc;
  EngineStats stats;
  RebuildSchedule schedule;
};
static_assert(std::is_trivially_copyable_v<EngineScalars>);

// The neighbour-shell engine's scalars (section "shells"; its arrays "shell_centre" and
// "shell_built"). Their presence marks a checkpoint of the shell engine; the cell engine's
// checkpoints have none of the three (and are byte for byte what they were before).
struct ShellScalars {
  double skin = 0, strain_span = 0;
  std::uint64_t lists = 0;  // checksum of the lists (EngineImage::shell_lists)
};
static_assert(std::is_trivially_copyable_v<ShellScalars>);

}  // namespace

void put_engine_image(io::CheckpointBuilder& b, const EngineImage& img) {
  b.put("engine",
        EngineScalars{img.le, img.t_now, img.t_base, img.sigma, img.acc, img.stats, img.schedule});
  b.put("particles", img.particles);
  b.put("events", img.events);
  b.put("image", img.image);
  b.put("last_collision", img.last_collision);
  b.put("order", img.order);  // empty when the engine keeps the input numbering
  if (!img.omega.empty()) b.put("omega", img.omega);  // rough spheres: the spins
  if (!img.diameter.empty()) {  // mixtures (docs/mixtures.md): sizes, masses, growth rate
    b.put("diameter", img.diameter);
    b.put("mass", img.mass);
    b.put("species", img.species);
    b.put("growth", img.growth);
  }
  if (!img.shell_centre.empty()) {  // the neighbour-shell engine (docs/engine.md)
    b.put("shells", ShellScalars{img.shell_skin, img.shell_strain_span, img.shell_lists});
    b.put("shell_centre", img.shell_centre);
    b.put("shell_built", img.shell_built);
  }
}

void put_engine_image(io::CheckpointWriter& w, std::size_t n, const EngineImagePiece& piece,
                      std::size_t rows) {
  if (rows == 0) rows = 1;
  // The scalars, whether the engine has spins (rough spheres) and sizes (mixtures), from a piece
  // of one row.
  // The shells' rows of that piece say whether it is the neighbour-shell engine, and the piece
  // carries the lists' checksum (one pass over the lists).
  const EngineImage head = piece(0, std::min<std::size_t>(n, 1),
                                 kImageOmega | kImageSizes | kImageShells | kImageShellSum);
  w.put("engine", EngineScalars{head.le, head.t_now, head.t_base, head.sigma, head.acc, head.stats,
                                head.schedule});
  const auto stream = [&]<class T>(const char* name, unsigned part,
                                   std::vector<T> EngineImage::*member) {
    w.begin_array<T>(name, n);
    for (std::size_t b = 0; b < n; b += rows) {
      const EngineImage img = piece(b, std::min(n, b + rows), part);
      w.append(std::span<const T>(img.*member));
    }
  };
  stream("particles", kImageParticles, &EngineImage::particles);
  stream("events", kImageEvents, &EngineImage::events);
  stream("image", kImageImage, &EngineImage::image);
  stream("last_collision", kImageLastCollision, &EngineImage::last_collision);
  stream("order", kImageOrder, &EngineImage::order);
  if (!head.omega.empty()) stream("omega", kImageOmega, &EngineImage::omega);
  if (!head.diameter.empty()) {  // mixtures, as put_engine_image(CheckpointBuilder&) writes them
    stream("diameter", kImageSizes, &EngineImage::diameter);
    stream("mass", kImageSizes, &EngineImage::mass);
    if (head.species.empty()) {
      w.put("species", std::vector<std::int32_t>{});
    } else {
      stream("species", kImageSizes, &EngineImage::species);
    }
    w.put("growth", head.growth);
  }
  if (!head.shell_centre.empty()) {  // as put_engine_image(CheckpointBuilder&) writes them
    w.put("shells", ShellScalars{head.shell_skin, head.shell_strain_span, head.shell_lists});
    stream("shell_centre", kImageShells, &EngineImage::shell_centre);
    stream("shell_built", kImageShells, &EngineImage::shell_built);
  }
}

namespace {

// The neighbour-shell engine's sections, if the checkpoint has them (read whole: the shell
// engine is made from the whole image).
void get_shells(const io::CheckpointReader& r, const std::string& what, EngineImage& img) {
  if (!r.has("shells")) return;  // written by the cell engine
  const auto sh = r.get<ShellScalars>("shells");
  img.shell_skin = sh.skin;
  img.shell_strain_span = sh.strain_span;
  img.shell_lists = sh.lists;
  img.shell_centre = r.get_vector<Vec3>("shell_centre");
  img.shell_built = r.get_vector<double>("shell_built");
  if (img.shell_centre.empty()) {
    throw std::runtime_error(what + ": a neighbour-shell checkpoint without shell centres");
  }
}

}  // namespace

EngineImage get_engine_image(const io::CheckpointReader& r, const std::string& what) {
  const auto sc = r.get<EngineScalars>("engine");
  EngineImage img;
  img.le = sc.le;
  img.t_now = sc.t_now;
  img.t_base = sc.t_base;
  img.sigma = sc.sigma;
  img.acc = sc.acc;
  img.stats = sc.stats;
  img.schedule = sc.schedule;
  img.particles = r.get_vector<Particle>("particles");
  img.events = r.get_vector<EventSlot>("events");
  img.image = r.get_vector<std::array<std::int32_t, 3>>("image");
  img.last_collision = r.get_vector<double>("last_collision");
  if (r.has("order")) img.order = r.get_vector<std::int32_t>("order");
  if (r.has("omega")) img.omega = r.get_vector<Vec3>("omega");
  if (r.has("diameter")) {
    img.diameter = r.get_vector<double>("diameter");
    img.mass = r.get_vector<double>("mass");
    img.species = r.get_vector<std::int32_t>("species");
    img.growth = r.get<double>("growth");
  }
  get_shells(r, what, img);
  const std::size_t n = img.particles.size();
  if (img.events.size() != n || img.image.size() != n || img.last_collision.size() != n ||
      (!img.order.empty() && img.order.size() != n) ||
      (!img.omega.empty() && img.omega.size() != n) ||
      (!img.diameter.empty() && (img.diameter.size() != n || img.mass.size() != n)) ||
      (!img.species.empty() && img.species.size() != n) ||
      (!img.shell_centre.empty() &&
       (img.shell_centre.size() != n || img.shell_built.size() != n))) {
    throw std::runtime_error(what + ": particle arrays differ in length");
  }
  return img;
}

EngineImagePieces get_engine_image_pieces(const io::CheckpointReader& r, const std::string& what,
                                          std::size_t rows) {
  const auto sc = r.get<EngineScalars>("engine");
  EngineImagePieces src;
  EngineImage& head = src.head;
  head.le = sc.le;
  head.t_now = sc.t_now;
  head.t_base = sc.t_base;
  head.sigma = sc.sigma;
  head.acc = sc.acc;
  head.stats = sc.stats;
  head.schedule = sc.schedule;
  const std::size_t n = r.array_size<Particle>("particles");
  src.n = n;
  src.rows = rows;
  src.has_order = r.has("order") && r.array_size<std::int32_t>("order") > 0;
  src.has_omega = r.has("omega") && r.array_size<Vec3>("omega") > 0;
  if (r.has("diameter")) {  // mixtures: the sizes whole (their engines take the whole image)
    head.diameter = r.get_vector<double>("diameter");
    head.mass = r.get_vector<double>("mass");
    head.species = r.get_vector<std::int32_t>("species");
    head.growth = r.get<double>("growth");
  }
  get_shells(r, what, head);  // the shell engine takes the whole image (head included)
  const std::size_t order = r.has("order") ? r.array_size<std::int32_t>("order") : 0;
  const std::size_t omega = r.has("omega") ? r.array_size<Vec3>("omega") : 0;
  if (r.array_size<EventSlot>("events") != n ||
      r.array_size<std::array<std::int32_t, 3>>("image") != n ||
      r.array_size<double>("last_collision") != n || (order != 0 && order != n) ||
      (omega != 0 && omega != n) ||
      (!head.diameter.empty() && (head.diameter.size() != n || head.mass.size() != n)) ||
      (!head.species.empty() && head.species.size() != n) ||
      (!head.shell_centre.empty() &&
       (head.shell_centre.size() != n || head.shell_built.size() != n))) {
    throw std::runtime_error(what + ": particle arrays differ in length");
  }
  src.piece = [r](std::size_t begin, std::size_t end, unsigned parts) {
    EngineImage img;
    const std::size_t m = end - begin;
    if (parts & kImageParticles) img.particles = r.get_range<Particle>("particles", begin, m);
    if (parts & kImageEvents) img.events = r.get_range<EventSlot>("events", begin, m);
    if (parts & kImageImage)
      img.image = r.get_range<std::array<std::int32_t, 3>>("image", begin, m);
    if (parts & kImageLastCollision) {
      img.last_collision = r.get_range<double>("last_collision", begin, m);
    }
    if ((parts & kImageOrder) && r.has("order") && r.array_size<std::int32_t>("order") > 0) {
      img.order = r.get_range<std::int32_t>("order", begin, m);
    }
    if ((parts & kImageOmega) && r.has("omega") && r.array_size<Vec3>("omega") > 0) {
      img.omega = r.get_range<Vec3>("omega", begin, m);
    }
    return img;
  };
  return src;
}

void put_rule(io::CheckpointBuilder& b, const AnyRule& rule) {
  b.put("rule", rule_name(rule));
  b.put("rule_parameters", rule_values(rule));
}

void put_rule(io::CheckpointWriter& w, const AnyRule& rule) {
  w.put("rule", rule_name(rule));
  w.put("rule_parameters", rule_values(rule));
}

AnyRule get_rule(const io::CheckpointReader& r, const std::string& what) {
  const std::string name = r.get_string("rule");
  const std::vector<double> values = r.get_vector<double>("rule_parameters");
  if (!Rules::make(name)) {
    std::string known;
    for (const auto n : Rules::names()) known += (known.empty() ? "" : ", ") + std::string(n);
    throw std::runtime_error(what + ": collision rule '" + name +
                             "' is unknown to this build (it knows " + known + ")");
  }
  std::optional<AnyRule> rule = rule_from_values(name, values);
  if (!rule) {
    throw std::runtime_error(what + ": collision rule '" + name + "' has " +
                             std::to_string(values.size()) +
                             " parameters in the checkpoint, this build expects " +
                             std::to_string(rule_values(*Rules::make(name)).size()));
  }
  return *rule;
}

}  // namespace granshear::simulation
