// The scans' AVX2 forms (simd_scan_avx2.hpp, EngineOptions::avx2) change no result: the same
// runs with and without them end in the same state, bit for bit, and the same event counts.
// (Lane by lane, the forms are checked in tests/unit/engine_pair_kernel_test.cpp.)
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>

#include "engine/simd_scan_avx2.hpp"
#include "support/engine_fixtures.hpp"

namespace granshear {
namespace {

template <bool Shells>
void same_with_and_without(const SystemState& s0, double alpha, std::uint64_t collisions) {
  if (!simd_scan::avx2_available()) GTEST_SKIP() << "this CPU has no AVX2";
  const EngineOptions on = Shells ? testing::shell_options(0.5, 1.0) : EngineOptions{};
  EngineOptions off = on;
  off.avx2 = 0;
  EventEngine<ConstantAlpha, SmoothSpheres, Shells> a(s0, ConstantAlpha{alpha}, on);
  EventEngine<ConstantAlpha, SmoothSpheres, Shells> b(s0, ConstantAlpha{alpha}, off);
  a.run(collisions);
  b.run(collisions);
  const SystemState x = a.state(), y = b.state();
  ASSERT_EQ(x.size(), y.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      ASSERT_EQ(std::bit_cast<std::uint64_t>(x.r[i][c]), std::bit_cast<std::uint64_t>(y.r[i][c]))
          << "grain " << i;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(x.v[i][c]), std::bit_cast<std::uint64_t>(y.v[i][c]))
          << "grain " << i;
    }
  }
  EXPECT_EQ(std::bit_cast<std::uint64_t>(x.time), std::bit_cast<std::uint64_t>(y.time));
  EXPECT_EQ(a.stats().events, b.stats().events);
  EXPECT_EQ(a.stats().pair_tests, b.stats().pair_tests);
}

TEST(EngineAvx2, DiluteShearedSameTrajectory) {
  same_with_and_without<false>(testing::melted_fluid(2048, 0.25, 1.0, 91, 2), 0.7, 40000);
}
TEST(EngineAvx2, DenseElasticSameTrajectory) {
  same_with_and_without<false>(testing::melted_fluid(2048, 0.85, 0.0, 92, 2), 1.0, 40000);
}
TEST(EngineAvx2, ShellsShearedSameTrajectory) {
  same_with_and_without<true>(testing::melted_fluid(2048, 0.85, 1.0, 93, 2), 0.8, 40000);
}

}  // namespace
}  // namespace granshear
