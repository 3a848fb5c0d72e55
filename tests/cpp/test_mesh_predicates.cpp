// The shared geometric tests (mesh_predicates.hpp, vec3.hpp) on hand-built triangles with exact answers.
#include <gtest/gtest.h>

#include <cmath>

#include "surfsynth/remesh/mesh_predicates.hpp"

using namespace surfsynth;

TEST(MeshPredicates, TriangleMeasures) {
  const Vec3 a{0, 0, 0}, b{2, 0, 0}, c{0, 1, 0};
  EXPECT_EQ(triangle_normal(a, b, c), (Vec3{0, 0, 2}));
  EXPECT_DOUBLE_EQ(triangle_area(a, b, c), 1.0);
  EXPECT_DOUBLE_EQ(angle_between(sub(b, a), sub(c, a)), M_PI / 2);
  const Point p(0, 0, 0), q(1, 0, 0), r(0.5, std::sqrt(3.0) / 2, 0);
  EXPECT_NEAR(smallest_corner_angle(p, q, r), M_PI / 3, 1e-12);
  EXPECT_EQ(to_vec(triangle_normal(to_point(a), to_point(b), to_point(c))), triangle_normal(a, b, c));
}

TEST(MeshPredicates, FoldTestsByMinimumCosine) {
  const Point up(0, 0, 1), tilted(0, std::sin(M_PI / 3 + 0.01), std::cos(M_PI / 3 + 0.01));  // just past 60 degrees
  EXPECT_TRUE(cos_below(up, 1, tilted, 1, kRemeshMinCos));
  EXPECT_TRUE(cos_above(up, 1, tilted, 1, kRepairMinCos));
  EXPECT_TRUE(cos_above(up, 1, tilted, 1, kAngleRepairMinCos));
  EXPECT_FALSE(cos_above(up, 1, -up, 1, kAngleRepairMinCos));
  EXPECT_GT(kRemeshMinCos, kRepairMinCos);
  EXPECT_GT(kRepairMinCos, kAngleRepairMinCos);
}

TEST(MeshPredicates, FlipNormalsAndMeanEdgeLengths) {
  // The unit square split along (0, 2): flipping gives the other diagonal, all normals +z.
  SurfaceMesh mesh = to_surface_mesh({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 3}});
  for (auto e : mesh.edges()) {
    if (mesh.is_boundary(e)) continue;
    const FlipNormals f = flip_normals(mesh, e);
    EXPECT_DOUBLE_EQ(f.l1, 1.0);
    EXPECT_DOUBLE_EQ(f.l2, 1.0);
    EXPECT_DOUBLE_EQ(f.lo, 2.0);
    EXPECT_GT(f.n1[2], 0);
    EXPECT_GT(f.n2[2], 0);
  }
  EXPECT_DOUBLE_EQ(mean_boundary_edge_length(mesh), 1.0);
  EXPECT_DOUBLE_EQ(mean_edge_length(mesh), (4.0 + std::sqrt(2.0)) / 5.0);
}

TEST(MeshPredicates, SortedHalfedgesPairAnEdgesHalves) {
  const std::vector<HalfedgeKey> h = sorted_halfedges({{0, 1, 2}, {0, 2, 3}});
  ASSERT_EQ(h.size(), 6u);
  for (size_t i = 1; i < h.size(); ++i) EXPECT_TRUE(h[i - 1].key < h[i].key || h[i - 1].id < h[i].id);
  int shared = 0;
  for (size_t i = 1; i < h.size(); ++i) shared += h[i].key == h[i - 1].key;
  EXPECT_EQ(shared, 1);  // edge (0, 2) only
}
