// Feature lines: detection, the curves vertices move along, remeshing and subdivision keeping them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "surface_fixtures.hpp"
#include "surfsynth/base/errors.hpp"
#include "surfsynth/remesh/feature_lines.hpp"
#include "surfsynth/remesh/remesh.hpp"
#include "surfsynth/hierarchy/surface_hierarchy.hpp"
#include "surfsynth/base/vec3.hpp"

using namespace surfsynth;

namespace {

// Does p lie on an edge of the cube [-1, 1]^3 (two coordinates at +-1)?
bool on_cube_edge(const Vec3& p, double tol) {
  int at_face = 0;
  for (double c : p) at_face += std::abs(std::abs(c) - 1.0) <= tol;
  return at_face >= 2 && std::max({std::abs(p[0]), std::abs(p[1]), std::abs(p[2])}) <= 1.0 + tol;
}

bool on_cube(const Vec3& p, double tol) {
  return std::abs(std::max({std::abs(p[0]), std::abs(p[1]), std::abs(p[2])}) - 1.0) <= tol;
}

bool is_cube_corner(const Vec3& p) {
  return std::abs(p[0]) == 1.0 && std::abs(p[1]) == 1.0 && std::abs(p[2]) == 1.0;
}

double edge_length_of(const fixtures::Mesh& m) {
  double sum = 0;
  for (const Triangle& t : m.faces) sum += length(sub(m.positions[t[0]], m.positions[t[1]]));
  return sum / double(m.faces.size());
}

}  // namespace

TEST(FeatureLines, CubeHasTwelveLinesAndEightCorners) {
  const fixtures::Mesh cube = fixtures::box(4);
  const FeatureLines lines = find_feature_lines(cube.positions, cube.faces, FeatureOptions{}, {});
  EXPECT_EQ(lines.edges.size(), 48u);  // 12 cube edges of 4 mesh edges
  ASSERT_EQ(lines.corners.size(), 8u);
  for (int32_t c : lines.corners) EXPECT_TRUE(is_cube_corner(cube.positions[c]));
  for (const Edge& e : lines.edges) {
    EXPECT_LT(e[0], e[1]);
    EXPECT_TRUE(on_cube_edge(cube.positions[e[0]], 0) && on_cube_edge(cube.positions[e[1]], 0));
  }
  FeatureOptions off;
  off.mode = FeatureMode::Off;
  EXPECT_TRUE(find_feature_lines(cube.positions, cube.faces, off, {}).empty());
  // Only the given edges: one edge of a face's diagonal (not sharp), its ends are corners (line ends).
  FeatureOptions given;
  given.mode = FeatureMode::Edges;
  const Triangle& t = cube.faces[0];
  const FeatureLines one = find_feature_lines(cube.positions, cube.faces, given, {{t[0], t[2]}});
  ASSERT_EQ(one.edges.size(), 1u);
  EXPECT_EQ(one.corners.size(), 2u);
  FeatureOptions bad;
  EXPECT_THROW(parse_mode(kFeatureModes, "features", "sharp"), InputError);
  bad.angle_deg = 180;
  EXPECT_THROW(find_feature_lines(cube.positions, cube.faces, bad, {}), InputError);
}

TEST(FeatureLines, ANoisySphereHasNone) {
  // Radial noise of a third of an edge makes many edges sharper than 40 degrees, in ragged pieces
  // no coarser base could follow: none of them is a feature line.
  fixtures::Mesh m = fixtures::octasphere(4);
  const double h = edge_length_of(m);
  uint64_t s = 12345;
  for (Vec3& p : m.positions) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    const double r = 1.0 + 0.35 * h * (double(s >> 11) / double(1ull << 53) - 0.5) * 2.0;
    p = scaled(p, r);
  }
  int sharp = 0;
  {
    FeatureOptions edges_only;
    edges_only.mode = FeatureMode::Edges;
    Level level;
    level.positions = m.positions;
    level.faces = m.faces;
    complete_level(level);
    for (int32_t f = 0; f < level.face_count(); ++f)
      for (int e = 0; e < 3; ++e) {
        const int32_t g = level.twins[f][e] / 3;
        const auto normal = [&](int32_t k) {
          const Triangle& t = m.faces[k];
          return normalised(cross(sub(m.positions[t[1]], m.positions[t[0]]), sub(m.positions[t[2]], m.positions[t[0]])));
        };
        sharp += dot(normal(f), normal(g)) < std::cos(40.0 * M_PI / 180.0);
      }
  }
  EXPECT_GT(sharp, 20);
  const double base_edge = 4 * h;  // a 2000-face base of this 2048-face sphere would have ~h
  const FeatureLines lines = find_feature_lines(m.positions, m.faces, FeatureOptions{}, {}, kMinLineEdges * base_edge);
  EXPECT_TRUE(lines.empty()) << lines.edges.size() << " feature edges";
}

TEST(FeatureCurves, PlacesMidpointsAndSlidesAlongTheirLine) {
  // An L: (0,0,0) -> (1,0,0) -> (1,1,0), a corner at its turn; and a 16-gon loop without corners.
  std::vector<Vec3> p = {{0, 0, 0}, {0.5, 0, 0}, {1, 0, 0}, {1, 0.5, 0}, {1, 1, 0}};
  FeatureLines lines;
  lines.edges = {{0, 1}, {1, 2}, {2, 3}, {3, 4}};
  lines.corners = {0, 2, 4};
  for (int k = 0; k < 16; ++k) {
    p.push_back({5 + std::cos(2 * M_PI * k / 16), std::sin(2 * M_PI * k / 16), 0});
    lines.edges.push_back({5 + k, 5 + (k + 1) % 16});
  }
  const FeatureCurves curves(p, lines);
  auto near = [](const Vec3& a, const Vec3& b) { return length(sub(a, b)) < 1e-12; };
  EXPECT_TRUE(near(curves.midpoint({0.2, 0, 0}, {1, 0, 0}), {0.6, 0, 0}));
  // The corner belongs to both legs: it is placed on the leg of the other point.
  EXPECT_TRUE(near(curves.midpoint({1, 0, 0}, {1, 0.4, 0}), {1, 0.2, 0}));
  EXPECT_TRUE(near(curves.midpoint({1, 0.4, 0}, {1, 0, 0}), {1, 0.2, 0}));
  EXPECT_NEAR(curves.arc({0.2, 0, 0}, {1, 0, 0}), 0.8, 1e-12);
  EXPECT_TRUE(std::isinf(curves.arc({0.5, 0, 0}, {1, 0.5, 0})));  // two lines
  EXPECT_TRUE(near(curves.slide_between({0.3, 0, 0}, {0, 0, 0}, {1, 0, 0}, 1.0), {0.5, 0, 0}));
  EXPECT_TRUE(near(curves.slide_between({0.3, 0, 0}, {0, 0, 0}, {1, 0, 0}, 0.5), {0.4, 0, 0}));
  EXPECT_TRUE(near(curves.closest({2, 0.5, 0}), {1, 0.5, 0}));
  // On the loop the midpoint goes the short way, across the loop's seam.
  EXPECT_TRUE(near(curves.midpoint(p[5 + 15], p[5 + 1]), p[5]));
  EXPECT_TRUE(near(curves.midpoint(p[5 + 1], p[5 + 15]), p[5]));
  EXPECT_NEAR(curves.arc(p[5 + 15], p[5 + 1]), 2 * length(sub(p[5], p[6])), 1e-12);
}

TEST(FeatureRemesh, CubeKeepsItsEdgesAndCorners) {
  const fixtures::Mesh cube = fixtures::box(8);
  RemeshOptions o;
  o.target_faces = 1000;
  const RemeshResult r = remesh(cube.positions, cube.faces, o);
  EXPECT_EQ(r.stats.feature_edges_in, 96);
  EXPECT_EQ(r.stats.corners_in, 8);
  EXPECT_EQ(r.stats.corners_out, 8);
  EXPECT_TRUE(r.stats.two_colourable);
  EXPECT_NEAR(double(r.faces.size()), 1000.0, 80.0);
  EXPECT_LT(r.stats.hausdorff_rel, 1e-9);
  for (const Vec3& p : r.positions) EXPECT_TRUE(on_cube(p, 1e-12));
  for (const Edge& e : r.features.edges)
    EXPECT_TRUE(on_cube_edge(r.positions[e[0]], 1e-12) && on_cube_edge(r.positions[e[1]], 1e-12));
  // Every point of every cube edge lies on an output feature edge.
  std::vector<std::array<int32_t, 2>> segments(r.features.edges.begin(), r.features.edges.end());
  const ClosestPointTree lines = ClosestPointTree::from_segments(r.positions, segments);
  for (int axis = 0; axis < 3; ++axis)
    for (double a : {-1.0, 1.0})
      for (double b : {-1.0, 1.0})
        for (double t = -1; t <= 1; t += 0.05) {
          Vec3 q;
          q[axis] = t, q[(axis + 1) % 3] = a, q[(axis + 2) % 3] = b;
          EXPECT_LT(lines.closest(q).distance2, 1e-20);
        }
  // Without features the edges are rounded off.
  o.features = FeatureMode::Off;
  EXPECT_GT(remesh(cube.positions, cube.faces, o).stats.hausdorff_rel, 0.005);
}

TEST(FeatureRemesh, GivenEdgesMustBeEdgesOfTheMesh) {
  const fixtures::Mesh cube = fixtures::box(2);
  RemeshOptions o;
  o.target_faces = 100;
  o.feature_edges = {{0, int32_t(cube.positions.size())}};
  EXPECT_THROW(remesh(cube.positions, cube.faces, o), InputError);
  const Triangle& t = cube.faces[0];
  o.feature_edges = {{t[0], t[1]}};
  EXPECT_NO_THROW(remesh(cube.positions, cube.faces, o));
  // Two vertices of different faces only.
  int32_t far = 0;
  for (size_t v = 0; v < cube.positions.size(); ++v)
    if (length(sub(cube.positions[v], cube.positions[t[0]])) > 3) far = int32_t(v);
  o.feature_edges = {{t[0], far}};
  EXPECT_THROW(remesh(cube.positions, cube.faces, o), InputError);
}

TEST(FeatureSubdivision, CubeEdgesStayStraightAndCornersStayAtEveryLevel) {
  const fixtures::Mesh cube = fixtures::box(6);
  RemeshOptions o;
  o.target_faces = 600;
  const SurfaceHierarchy s = build_surface_hierarchy(cube.positions, cube.faces, 4, o);
  size_t previous = 0;
  for (const Level& level : s.hierarchy.levels) {
    ASSERT_TRUE(level.has_creases());
    size_t creases = 0, corners = 0;
    for (size_t f = 0; f < level.faces.size(); ++f)
      for (int e = 0; e < 3; ++e) {
        if (!level.creases[f][e]) continue;
        ++creases;
        EXPECT_TRUE(on_cube_edge(level.positions[level.faces[f][e]], 1e-9));
      }
    for (size_t v = 0; v < level.positions.size(); ++v) {
      EXPECT_TRUE(on_cube(level.positions[v], 1e-9));  // the sides stay flat, too
      if (!level.corner_vertices[v]) continue;
      ++corners;
      EXPECT_TRUE(is_cube_corner(level.positions[v]));
    }
    EXPECT_EQ(corners, 8u);
    if (previous) {
      EXPECT_EQ(creases, 2 * previous);  // halfedges: each crease edge splits in two
    }
    previous = creases;
  }
}

TEST(FeatureSubdivision, SmoothMeshesHaveNoCreases) {
  const fixtures::Mesh sphere = fixtures::octasphere(4);
  RemeshOptions o;
  o.target_faces = 500;
  const SurfaceHierarchy with = build_surface_hierarchy(sphere.positions, sphere.faces, 3, o);
  o.features = FeatureMode::Off;
  const SurfaceHierarchy without = build_surface_hierarchy(sphere.positions, sphere.faces, 3, o);
  EXPECT_EQ(with.remesh.stats.feature_edges_in, 0);
  for (int k = 0; k < 3; ++k) {
    EXPECT_FALSE(with.hierarchy.levels[k].has_creases());
    EXPECT_EQ(with.hierarchy.levels[k].positions, without.hierarchy.levels[k].positions);
  }
}
