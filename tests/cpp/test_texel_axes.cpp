// Texel-aligned copies: the bake target's u direction found on the surface, inherited by children,
// and the turn that puts a copy's texels on the sample's pixel grid.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "surface_fixtures.hpp"
#include "surfsynth/synthesis/coherent/copy_frames.hpp"
#include "surfsynth/base/errors.hpp"
#include "surfsynth/bake/texel_axes.hpp"

using namespace surfsynth;

TEST(TexelAxes, UDirectionOfAUvTriangle) {
  // u runs along y here (the UV square turned a quarter): dP/du = (0, 2, 0) for a 2 x 2 triangle.
  const Vec3 d = uv_u_direction({0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0, 0}, {0, -1}, {1, 0});
  EXPECT_NEAR(d[0], 0, 1e-12);
  EXPECT_NEAR(d[1], 2, 1e-12);
  EXPECT_NEAR(d[2], 0, 1e-12);
  const Vec3 none = uv_u_direction({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0}, {0, 0}, {0, 0});
  EXPECT_EQ(none, (Vec3{0, 0, 0}));
}

TEST(TexelAxes, EachFaceTakesItsClosestTargetFace) {
  // Target: two triangles side by side, the left one's u along +x, the right one's along +y.
  const std::vector<Vec3> tp{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {2, 0, 0}, {2, 1, 0}};
  const std::vector<Triangle> tf{{0, 1, 2}, {1, 3, 4}};
  const std::vector<std::array<std::array<float, 2>, 3>> uv{{{{0, 0}, {1, 0}, {1, 1}}}, {{{0, 0}, {0, -1}, {1, -1}}}};
  Level level;
  level.positions = {{0.1, 0.0, 0}, {0.9, 0.0, 0}, {0.9, 0.6, 0}, {1.1, 0.0, 0}, {1.9, 0.0, 0}, {1.9, 0.6, 0}};
  level.faces = {{0, 1, 2}, {3, 4, 5}};
  complete_level(level);
  const std::vector<Vec3> axes = texel_axes(level, tp, tf, uv);
  ASSERT_EQ(axes.size(), 2u);
  EXPECT_NEAR(axes[0][0], 1, 1e-12);
  EXPECT_NEAR(axes[1][1], 1, 1e-12);
  // Children inherit their parent's axis.
  Level child = level;
  child.parents = {1, 0};
  const std::vector<Vec3> inherited = inherited_texel_axes(child, axes);
  EXPECT_EQ(inherited[0], axes[1]);
  EXPECT_EQ(inherited[1], axes[0]);
  EXPECT_THROW(texel_axes(level, tp, tf, {}), InputError);
}

TEST(TexelAxes, TurnReachesAnAlignedOrientation) {
  // The texels show the input image turned by -alpha (grid 0) or 90 degrees - alpha (grid 1), alpha
  // = angle + axis_angle; after the turn it is 0 or 90 degrees, and the turn is the smallest that does.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  for (int trial = 0; trial < 2000; ++trial) {
    const double angle = u(rng), axis = u(rng);
    for (int grid = 0; grid < 2; ++grid) {
      const double turn = turn_to_aligned(angle, axis, grid);
      const double alpha = angle + turn + axis;
      const double shown = std::remainder((grid == 0 ? 0.0 : M_PI / 2) - alpha, 2 * M_PI);
      const double off = std::min(std::abs(shown), std::abs(shown - M_PI / 2));
      ASSERT_LT(off, 1e-9) << angle << " " << axis << " " << grid;
      ASSERT_LE(std::abs(turn), M_PI * 3 / 4 + 1e-9);
    }
  }
  EXPECT_NEAR(turn_to_aligned(0.1, 0.0, 0), -0.1, 1e-12);
  EXPECT_NEAR(turn_to_aligned(-M_PI / 2 + 0.1, 0.0, 0), -0.1, 1e-12);  // shown at 90 degrees
}
