// The engine image streamed into a checkpoint a piece at a time (engine_checkpoint.hpp) gives the
// file the whole image gives, byte for byte, for smooth and rough engines, renumbered or not; and
// the engine's pieces are the rows of its whole image.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <string>

#include "engine/initial_state.hpp"
#include "engine/mixture_engine.hpp"
#include "engine/mixture_state.hpp"
#include "engine/rough_engine.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint_file.hpp"
#include "io_test_support.hpp"
#include "simulation/engine_checkpoint.hpp"
#include "support/engine_fixtures.hpp"

namespace granshear::simulation {
namespace {

template <class Engine>
std::string whole_image_bytes(const Engine& e) {
  io::CheckpointBuilder b;
  b.put("before", 1.25);
  put_engine_image(b, e.image());
  put_rule(b, AnyRule(e.rule()));
  return b.bytes();
}

template <class Engine>
std::string streamed_image_bytes(const Engine& e, const std::filesystem::path& p,
                                 std::size_t rows) {
  io::CheckpointWriter w(p);
  w.put("before", 1.25);
  put_engine_image(
      w, e.size(),
      [&e](std::size_t begin, std::size_t end, unsigned parts) {
        return e.image(begin, end, parts);
      },
      rows);
  put_rule(w, AnyRule(e.rule()));
  w.commit();
  return io::read_file(p);
}

template <class Engine>
void expect_same_file(const Engine& e) {
  io::test::TempDir dir;
  const std::string whole = whole_image_bytes(e);
  // Pieces that divide N, that do not, of one row, and larger than N.
  for (std::size_t rows :
       {std::size_t{1}, std::size_t{7}, std::size_t{100}, e.size(), std::size_t{kImagePieceRows}}) {
    EXPECT_EQ(streamed_image_bytes(e, dir / "c.bin", rows), whole) << rows << " rows a piece";
  }
}

template <class Engine>
void expect_pieces_are_rows(const Engine& e) {
  const EngineImage all = e.image();
  const std::size_t n = e.size(), b = n / 3, end = n / 3 + 17;
  const EngineImage part = e.image(b, end, ~0u);
  ASSERT_EQ(part.particles.size(), end - b);
  for (std::size_t j = 0; j < end - b; ++j) {
    EXPECT_EQ(std::memcmp(&part.particles[j], &all.particles[b + j], sizeof(Particle)), 0) << j;
    EXPECT_EQ(std::memcmp(&part.events[j], &all.events[b + j], sizeof(EventSlot)), 0) << j;
    EXPECT_EQ(part.image[j], all.image[b + j]);
    EXPECT_EQ(part.last_collision[j], all.last_collision[b + j]);
    EXPECT_EQ(part.order[j], all.order[b + j]);
  }
  EXPECT_EQ(part.omega.size(), all.omega.empty() ? 0 : end - b);
  ASSERT_EQ(part.diameter.size(), all.diameter.empty() ? 0 : end - b);
  for (std::size_t j = 0; j < part.diameter.size(); ++j) {
    EXPECT_EQ(part.diameter[j], all.diameter[b + j]);
    EXPECT_EQ(part.mass[j], all.mass[b + j]);
    EXPECT_EQ(part.species[j], all.species[b + j]);
  }
  // Only the parts asked for.
  const EngineImage events = e.image(0, n, kImageEvents);
  EXPECT_TRUE(events.particles.empty());
  EXPECT_EQ(events.events.size(), n);
  EXPECT_TRUE(e.image(n, n, ~0u).particles.empty());
  EXPECT_THROW(e.image(2, 1, ~0u), std::out_of_range);
  EXPECT_THROW(e.image(0, n + 1, ~0u), std::out_of_range);
}

TEST(CheckpointStream, SmoothShearedEngine) {
  const SystemState s0 = testing::melted_fluid(500, 0.25, 0.8, 3, 2);
  EventEngine<ConstantAlpha> e(s0, ConstantAlpha{0.8});
  e.run(s0.collisions + 7000);
  expect_same_file(e);
  expect_pieces_are_rows(e);
}

TEST(CheckpointStream, RenumberedEngine) {
  // Internal numbering != original ids: pieces are in original ids like the whole image.
  EngineOptions opt;
  opt.renumber = 1;
  opt.rebase_every_collisions = 3000;
  const SystemState s0 = testing::melted_fluid(500, 0.25, 0.8, 4, 2);
  EventEngine<TCModel> e(s0, TCModel{0.7, 1e-3}, opt);
  e.run(s0.collisions + 15000);
  bool renumbered = false;
  const EngineImage img = e.image();
  for (std::size_t k = 0; k < img.order.size(); ++k)
    renumbered |= img.order[k] != static_cast<std::int32_t>(k);
  EXPECT_TRUE(renumbered);
  expect_same_file(e);
  expect_pieces_are_rows(e);
}

TEST(CheckpointStream, ShellEngineSheared) {
  // The neighbour-shell engine's centres and build times streamed like the other rows; read
  // back, the image continues in a shell engine exactly as the engine that wrote it.
  const SystemState s0 = testing::melted_fluid(500, 0.85, 0.5, 6, 2);
  EngineOptions opt;
  opt.renumber = 1;
  opt.shell_strain_span = 0.2;
  using Shells = EventEngine<ConstantAlpha, SmoothSpheres, true>;
  Shells e(s0, ConstantAlpha{0.8}, opt);
  e.run(s0.collisions + 6000);
  expect_same_file(e);
  expect_pieces_are_rows(e);
  const EngineImage all = e.image();
  const EngineImage part = e.image(10, 30, kImageShells);
  ASSERT_EQ(part.shell_centre.size(), 20u);
  for (std::size_t j = 0; j < 20; ++j) {
    EXPECT_EQ(part.shell_centre[j].x, all.shell_centre[10 + j].x);
    EXPECT_EQ(part.shell_built[j], all.shell_built[10 + j]);
  }
  EXPECT_EQ(e.image(0, 1, kImageShellSum).shell_lists, all.shell_lists);
  io::test::TempDir dir;
  streamed_image_bytes(e, dir / "c.bin", 64);
  const io::CheckpointReader r(dir / "c.bin");
  const EngineImage back = get_engine_image(r, "c.bin");
  EXPECT_TRUE(image_has_shells(back));
  Shells f(back, ConstantAlpha{0.8}, opt);
  e.run(s0.collisions + 12000);
  f.run(s0.collisions + 12000);
  EXPECT_EQ(e.state().r, f.state().r);
  EXPECT_EQ(e.stats().pair_tests, f.stats().pair_tests);
}

TEST(CheckpointStream, RoughEngineWithSpins) {
  SystemState s0 = testing::melted_fluid(500, 0.25, 0.5, 5, 2);
  maxwell_spins(s0, 1.0, 0.1, 5);
  RoughEngine<ConstantAlpha> e(s0, ConstantAlpha{0.9}, RoughSpheres{0.5, 0.4});
  e.run(s0.collisions + 5000);
  ASSERT_EQ(e.image().omega.size(), e.size());
  expect_same_file(e);
  expect_pieces_are_rows(e);
}

TEST(CheckpointStream, GrowingMixtureEngineWithSizes) {
  // A binary mixture (docs/mixtures.md), renumbered, its diameters still growing: the sizes,
  // masses, species and growth rate are streamed as the whole image writes them.
  std::vector<double> d, m;
  std::vector<std::int32_t> species;
  for (int i = 0; i < 300; ++i) {
    d.push_back(i % 2 ? 0.7 : 1.0);
    m.push_back(i % 2 ? 0.343 : 1.0);
    species.push_back(i % 2);
  }
  const SystemState s0 = compressed_mixture(d, m, species, 0.2, GrowthOptions{});
  EngineOptions opt;
  opt.renumber = 1;
  opt.rebase_every_collisions = 2000;
  MixtureEngine<ConstantAlpha> e(s0, ConstantAlpha{0.9}, Mixture{0.01, 1.3}, opt);
  e.run(s0.collisions + 6000);
  ASSERT_EQ(e.image().diameter.size(), e.size());
  expect_same_file(e);
  expect_pieces_are_rows(e);
}

}  // namespace
}  // namespace granshear::simulation
