// Lees-Edwards conventions pinned down (docs/model.md section 2): crossing y = +L/2 gives x -> x -
// delta and v_x -> v_x - a L (the reverse through -L/2), and a collision across the boundary
// happens at the hand-computed time with the hand-computed velocities.
#include <gtest/gtest.h>

#include "core/lees_edwards.hpp"
#include "engine/event_engine.hpp"
#include "rules/constant_alpha.hpp"

namespace granshear {
namespace {

TEST(LeesEdwards, CrossingTheTopShiftsXAndVx) {
  const LeesEdwards le{10.0, 0.5, 0.0};
  const double t = 0.6, gamma = le.strain(t), delta = le.offset(t);  // delta = a L t = 3
  EXPECT_DOUBLE_EQ(delta, 3.0);
  Vec3 r{1.0, 5.2, 0.0}, v{2.0, 1.0, 0.0};
  std::array<std::int32_t, 3> img{0, 0, 0};
  wrap_into_cell(r, v, le, gamma, &img);
  EXPECT_DOUBLE_EQ(r.y, 5.2 - 10.0);
  EXPECT_DOUBLE_EQ(r.x, 1.0 - 3.0);
  EXPECT_DOUBLE_EQ(v.x, 2.0 - 0.5 * 10.0);
  EXPECT_EQ(img[1], 1);
  // Through the bottom: the reverse.
  Vec3 r2{1.0, -5.2, 0.0}, v2{2.0, -1.0, 0.0};
  wrap_into_cell(r2, v2, le, gamma, &img);
  EXPECT_DOUBLE_EQ(r2.y, -5.2 + 10.0);
  EXPECT_DOUBLE_EQ(r2.x, 1.0 + 3.0);
  EXPECT_DOUBLE_EQ(v2.x, 2.0 + 5.0);
  // Peculiar velocity v_x - a y is unchanged by a crossing.
  EXPECT_DOUBLE_EQ(v.x - 0.5 * r.y, 2.0 - 0.5 * 5.2);
}

TEST(LeesEdwards, MinimumImageUsesTheMovingImage) {
  const LeesEdwards le{10.0, 0.5, 0.0};
  const double gamma = 0.3;  // delta = 3
  // i near the top, j near the bottom: j's image above sits at (x_j + 3, y_j + 10).
  Vec3 dr = Vec3{2.0, 4.8, 0.0} - Vec3{-1.2, -4.9, 0.0};
  Vec3 dv = Vec3{0.0, 0.0, 0.0} - Vec3{0.0, 0.0, 0.0};
  minimum_image(dr, dv, le, gamma, 0.1);
  EXPECT_NEAR(dr.y, 4.8 - (-4.9 + 10), 1e-14);
  EXPECT_NEAR(dr.x, 2.0 - (-1.2 + 3.0), 1e-14);
  EXPECT_NEAR(dv.x, -0.5 * 10, 1e-14);  // the image moves at +a L
}

TEST(LeesEdwards, HandComputedCollisionAcrossTheBoundary) {
  // Box L = 10, a = 0.2 (image velocity a L = 2), strain 0 at t = 0, both spheres at rest.
  // Sphere 0 at (0, 4.8), just below the top; sphere 1 at (-1.5, -4.8), just above the bottom.
  // The image of 1 above starts at (-1.5, 5.2) and moves at +2 in x, so with dy = -0.4 the two
  // touch when dx = 1.5 - 2 t = sqrt(1 - 0.16): t = (1.5 - sqrt(0.84)) / 2.
  const double L = 10.0, a = 0.2, alpha = 0.8;
  SystemState s;
  s.L = L;
  s.shear_rate = a;
  s.strain = 0.0;
  s.r = {{0.0, 4.8, 0.0}, {-1.5, -4.8, 0.0}};
  s.v = {{0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}};
  EventEngine<ConstantAlpha> e(s, ConstantAlpha{alpha});
  e.run(1);
  const double dx = std::sqrt(0.84), t = (1.5 - dx) / 2;
  EXPECT_NEAR(e.time(), t, 1e-14);
  EXPECT_EQ(e.collisions(), 1u);
  // Unit normal from the image to sphere 0 and the normal relative velocity u = q.(v_0 - v_img).
  const Vec3 q{dx, -0.4, 0.0};
  const double u = q.x * (0.0 - 2.0);
  const Vec3 dp = q * (-0.5 * (1 + alpha) * u);
  const SystemState out = e.state();
  EXPECT_NEAR(out.v[0].x, dp.x, 1e-14);
  EXPECT_NEAR(out.v[0].y, dp.y, 1e-14);
  EXPECT_NEAR(out.v[1].x, -dp.x, 1e-14);  // image velocity 2 - dp.x, minus a L
  EXPECT_NEAR(out.v[1].y, -dp.y, 1e-14);
  // Positions: both at rest until then, so unchanged.
  EXPECT_NEAR(out.r[0].x, 0.0, 1e-14);
  EXPECT_NEAR(out.r[1].x, -1.5, 1e-14);
}

}  // namespace
}  // namespace granshear
