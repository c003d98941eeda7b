// The run's memory-saving paths (issue 20) give what the whole copies give, bit for bit: an engine
// built from a state given up (SystemState&&) or from a checkpoint read a piece at a time
// (EngineImagePieces) continues exactly like one built from the whole state or image; a state
// taken with release_state() is state(); the engine's snapshot rows are those of its snapshot;
// observables, stage order, XYZ files and H5MD frames from a snapshot in pieces equal those from
// the whole snapshot.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>

#include "engine/initial_state.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint_file.hpp"
#include "io/h5md.hpp"
#include "io/xyz.hpp"
#include "io_test_support.hpp"
#include "observables/fourier_modes.hpp"
#include "observables/local_temperature.hpp"
#include "observables/order_parameter.hpp"
#include "observables/profiles.hpp"
#include "observables/temperature.hpp"
#include "simulation/engine_checkpoint.hpp"
#include "simulation/sampler.hpp"
#include "support/engine_fixtures.hpp"

namespace granshear::simulation {
namespace {

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

void expect_same_state(const SystemState& a, const SystemState& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(same_bits(a.time, b.time));
  EXPECT_TRUE(same_bits(a.strain, b.strain));
  EXPECT_EQ(a.collisions, b.collisions);
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(same_bits(a.r[i][k], b.r[i][k])) << i;
      ASSERT_TRUE(same_bits(a.v[i][k], b.v[i][k])) << i;
    }
    ASSERT_EQ(a.image[i], b.image[i]) << i;
    ASSERT_TRUE(same_bits(a.last_collision[i], b.last_collision[i])) << i;
  }
}

// A renumbered, sheared engine some way into its run (renumbering makes internal != original).
EventEngine<ConstantAlpha> running_engine(std::uint64_t more = 12000) {
  EngineOptions opt;
  opt.renumber = 1;
  opt.rebase_every_collisions = 3000;
  const SystemState s0 = testing::melted_fluid(500, 0.25, 0.8, 7, 2);
  EventEngine<ConstantAlpha> e(s0, ConstantAlpha{0.8}, opt);
  e.run(s0.collisions + more);
  return e;
}

TEST(Pieces, StageChangeFromAStateGivenUp) {
  EventEngine<ConstantAlpha> e = running_engine();
  const SystemState copy = e.state();
  SystemState given = e.release_state();
  EXPECT_EQ(e.size(), 0u);
  expect_same_state(copy, given);
  // The next stage: another rule and shear rate, from a copy and from the state given up.
  SystemState s = copy;
  set_shear_rate(s, 0.3);
  set_shear_rate(given, 0.3);
  EngineOptions opt;
  opt.renumber = 1;
  EventEngine<TCModel> a(s, TCModel{0.7, 1e-3}, opt);
  EventEngine<TCModel> b(std::move(given), TCModel{0.7, 1e-3}, opt);
  EXPECT_TRUE(given.r.empty() && given.v.empty() && given.image.empty());
  a.run(a.collisions() + 8000);
  b.run(b.collisions() + 8000);
  expect_same_state(a.state(), b.state());
}

TEST(Pieces, EngineFromACheckpointReadInPieces) {
  const EventEngine<ConstantAlpha> e = running_engine();
  io::test::TempDir dir;
  io::CheckpointBuilder builder;
  put_engine_image(builder, e.image());
  builder.write(dir / "c.bin");
  const io::CheckpointReader r(dir / "c.bin");
  EngineOptions opt;
  opt.renumber = 1;
  opt.rebase_every_collisions = 3000;
  EventEngine<ConstantAlpha> whole(get_engine_image(r, "c"), ConstantAlpha{0.8}, opt);
  for (std::size_t rows : {std::size_t{1}, std::size_t{7}, std::size_t{16384}}) {
    EventEngine<ConstantAlpha> pieces(get_engine_image_pieces(r, "c", rows), ConstantAlpha{0.8},
                                      opt);
    EventEngine<ConstantAlpha> w = whole;
    pieces.run(pieces.collisions() + 9000);
    w.run(w.collisions() + 9000);
    expect_same_state(w.state(), pieces.state());
    EXPECT_EQ(w.stats().events, pieces.stats().events) << rows;
  }
  // Arrays of different lengths are refused as from the whole image.
  io::CheckpointBuilder bad;
  EngineImage img = e.image();
  img.last_collision.pop_back();
  put_engine_image(bad, img);
  bad.write(dir / "bad.bin");
  const io::CheckpointReader rb(dir / "bad.bin");
  EXPECT_THROW(get_engine_image_pieces(rb, "bad"), std::runtime_error);
}

// The engine's snapshot in pieces of `rows` grains.
template <class Engine>
SnapshotPieces engine_pieces(const Engine& e, Snapshot& scratch, std::size_t rows) {
  return [&e, &scratch, rows](SnapshotVisitor f) {
    for (std::size_t b = 0; b < e.size(); b += rows) {
      e.snapshot_rows(b, std::min(e.size(), b + rows), scratch);
      f(scratch);
    }
  };
}

TEST(Pieces, SnapshotRowsAreTheSnapshot) {
  const EventEngine<ConstantAlpha> e = running_engine();
  const Snapshot whole = e.snapshot();
  Snapshot part;
  e.snapshot_rows(100, 137, part);
  ASSERT_EQ(part.size(), 37u);
  EXPECT_TRUE(same_bits(part.offset, whole.offset));
  for (std::size_t j = 0; j < part.size(); ++j) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_TRUE(same_bits(part.r[j][k], whole.r[100 + j][k]));
      EXPECT_TRUE(same_bits(part.v[j][k], whole.v[100 + j][k]));
    }
    EXPECT_EQ(part.image[j], whole.image[100 + j]);
  }
  EXPECT_THROW(e.snapshot_rows(0, e.size() + 1, part), std::out_of_range);
}

TEST(Pieces, ObservablesFromPiecesAreThoseOfTheWholeSnapshot) {
  const EventEngine<ConstantAlpha> e = running_engine();
  const Snapshot whole = e.snapshot();
  Snapshot scratch;
  for (std::size_t rows : {std::size_t{1}, std::size_t{33}, std::size_t{16384}}) {
    const SnapshotPieces each = engine_pieces(e, scratch, rows);
    Sampler a(e.size(), 8, 4, {1, 2}), b(e.size(), 8, 4, {1, 2});
    Accumulators window = e.accumulators();
    a.measure(whole, window, SampleContext{1, 0.8, 10, 0});
    b.measure(each, window, SampleContext{1, 0.8, 10, 0});
    ASSERT_EQ(a.values().size(), b.values().size());
    for (std::size_t k = 0; k < a.values().size(); ++k) {
      EXPECT_TRUE(same_bits(a.values()[k], b.values()[k]) ||
                  (std::isnan(a.values()[k]) && std::isnan(b.values()[k])))
          << a.value_names()[k] << " " << rows;
    }
    for (std::size_t k = 0; k < a.profile_y().bins(); ++k) {
      EXPECT_TRUE(same_bits(a.profile_y().T[k], b.profile_y().T[k]));
      EXPECT_TRUE(same_bits(a.profile_z().ux[k], b.profile_z().ux[k]));
    }
    const auto oa = observables::fcc_bragg_order(whole);
    const auto ob = observables::fcc_bragg_order(e.size(), each);
    EXPECT_TRUE(same_bits(oa.amplitude, ob.amplitude));
    EXPECT_THROW(observables::fcc_bragg_order(e.size() + 1, each), std::invalid_argument);
  }
}

TEST(Pieces, XyzAndH5mdFromPiecesAreThoseOfTheWholeSnapshot) {
  const EventEngine<ConstantAlpha> e = running_engine();
  const Snapshot whole = e.snapshot();
  Snapshot scratch;
  io::test::TempDir dir;
  io::write_xyz(dir / "whole.xyz", whole, {{"Stage", "x"}});
  io::write_xyz(dir / "pieces.xyz", e.size(), engine_pieces(e, scratch, 37), {{"Stage", "x"}});
  EXPECT_EQ(io::read_file(dir / "pieces.xyz"), io::read_file(dir / "whole.xyz"));
  EXPECT_THROW(io::write_xyz(dir / "short.xyz", e.size() + 1, engine_pieces(e, scratch, 37)),
               io::XyzError);

  io::H5mdMetadata meta;
  meta.author = "test";
  {
    io::H5mdWriter a(dir / "a.h5", e.size(), meta), b(dir / "b.h5", e.size(), meta);
    a.append_frame(whole, {1, 0.8});
    b.append_frame(engine_pieces(e, scratch, 37), {1, 0.8});
    a.append_frame(whole, {2, 0.7});
    b.append_frame(engine_pieces(e, scratch, 500), {2, 0.7});
  }
  const auto fa = io::read_h5md_frame(dir / "a.h5");
  const auto fb = io::read_h5md_frame(dir / "b.h5");
  ASSERT_EQ(fa.snapshot.size(), fb.snapshot.size());
  for (std::size_t i = 0; i < fa.snapshot.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(same_bits(fa.snapshot.r[i][k], fb.snapshot.r[i][k]));
      ASSERT_TRUE(same_bits(fa.snapshot.v[i][k], fb.snapshot.v[i][k]));
    }
    ASSERT_EQ(fa.snapshot.image[i], fb.snapshot.image[i]);
  }
}

}  // namespace
}  // namespace granshear::simulation
