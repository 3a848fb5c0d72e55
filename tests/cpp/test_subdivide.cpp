// Modified butterfly subdivision (§4.3; docs/design.md) and the surface hierarchy built on it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <cstring>
#include <map>

#include "surface_fixtures.hpp"
#include "surfsynth/base/errors.hpp"
#include "surfsynth/mesh/mesh_stats.hpp"
#include "surfsynth/hierarchy/subdivide.hpp"
#include "surfsynth/hierarchy/surface_hierarchy.hpp"

using namespace surfsynth;

namespace {

Level make_level(const fixtures::Mesh& m) {
  Level L;
  L.positions = m.positions;
  L.faces = m.faces;
  complete_level(L);
  L.parents.assign(L.faces.size(), kNone);
  return L;
}

// A fan: centre vertex 0 at the origin, K rim vertices on the unit circle at angles 2 pi j / K.
fixtures::Mesh fan(int K) {
  fixtures::Mesh m;
  m.positions.push_back({0, 0, 0});
  for (int j = 0; j < K; ++j) m.positions.push_back({std::cos(2 * M_PI * j / K), std::sin(2 * M_PI * j / K), 0});
  for (int j = 0; j < K; ++j) m.faces.push_back({0, 1 + j, 1 + (j + 1) % K});
  return m;
}

// The new point of the edge from vertex a to vertex b (either direction).
Vec3 edge_point(const Level& L, int32_t a, int32_t b) {
  for (int32_t f = 0; f < L.face_count(); ++f)
    for (int e = 0; e < 3; ++e)
      if ((L.faces[f][e] == a && L.faces[f][(e + 1) % 3] == b) || (L.faces[f][e] == b && L.faces[f][(e + 1) % 3] == a))
        return butterfly_point(L, f, e);
  ADD_FAILURE() << "no edge " << a << "-" << b;
  return {};
}

}  // namespace

TEST(Butterfly, OldVerticesBitIdenticalAndTopologyKept) {
  Level L = make_level(fixtures::octasphere(2));
  const Level C = subdivide_butterfly(L);
  ASSERT_GE(C.positions.size(), L.positions.size());
  EXPECT_EQ(0, std::memcmp(C.positions.data(), L.positions.data(), L.positions.size() * sizeof(Vec3)));
  EXPECT_EQ(C.face_count(), 4 * L.face_count());
  EXPECT_EQ(C.vertex_count(), L.vertex_count() + 3 * L.face_count() / 2);
  const Topology a = mesh_topology(L.positions, L.faces), b = mesh_topology(C.positions, C.faces);
  EXPECT_EQ(a.genus, b.genus);
  EXPECT_EQ(a.components, b.components);
  // Children layout: centre 4f, corners 4f+1..3 holding parent vertices v0, v1, v2.
  for (int32_t f = 0; f < L.face_count(); ++f) {
    ASSERT_EQ(L.children[f], (std::array<int32_t, 4>{4 * f, 4 * f + 1, 4 * f + 2, 4 * f + 3}));
    for (int s = 0; s < 3; ++s) EXPECT_EQ(C.faces[4 * f + 1 + s][0], L.faces[f][s]);
    for (int32_t v : C.faces[4 * f]) EXPECT_GE(v, L.vertex_count());
  }
}

TEST(Butterfly, PlanarLatticeGivesExactMidpoints) {
  const fixtures::Mesh m = fixtures::lattice(8, 7);
  Level L = make_level(m);
  const Level C = subdivide_butterfly(L);
  auto corner = [&](int32_t v) {  // the parallelogram's four corners, where the boundary turns
    return v == 0 || v == 8 || v == 7 * 9 || v == 7 * 9 + 8;
  };
  int checked = 0;
  for (int32_t f = 0; f < L.face_count(); ++f)
    for (int e = 0; e < 3; ++e) {
      const int32_t a = L.faces[f][e], b = L.faces[f][(e + 1) % 3];
      if (L.twins[f][e] == kNone) {
        // 4-point rule: exact where the four boundary points are collinear and evenly spaced.
        bool near_corner = corner(a) || corner(b);
        for (int32_t v : {a, b})
          for (int32_t g = 0; g < L.face_count(); ++g)
            for (int k = 0; k < 3; ++k)
              if (L.twins[g][k] == kNone && (L.faces[g][k] == v || L.faces[g][(k + 1) % 3] == v) &&
                  (corner(L.faces[g][k]) || corner(L.faces[g][(k + 1) % 3])))
                near_corner = true;
        if (near_corner) continue;
      }
      const int32_t mid = C.faces[4 * f][e];  // centre child vertex e is the point of edge e
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(C.positions[mid][c], 0.5 * (m.positions[a][c] + m.positions[b][c]), 1e-12);
      ++checked;
    }
  EXPECT_GT(checked, 300);
}

TEST(Butterfly, LiftedVertexWeightsOnRegularLattice) {
  // Lift one interior vertex (far from the boundary) of a flat regular lattice to z = 1: each new
  // edge vertex then has z = the lifted vertex's weight in that edge's 8-point stencil.
  fixtures::Mesh m = fixtures::lattice(10, 10);
  const int32_t lifted = 5 * 11 + 5;
  m.positions[lifted][2] = 1.0;
  Level L = make_level(m);
  const Level C = subdivide_butterfly(L);
  std::map<double, int> count;
  for (int32_t v = L.vertex_count(); v < C.vertex_count(); ++v) {
    const double z = C.positions[v][2];
    if (z != 0.0) ++count[z];
  }
  // 6 edges at the vertex (1/2), 6 opposite it in its faces (1/8), 12 with it as a wing (-1/16).
  EXPECT_EQ(count.size(), 3u);
  EXPECT_EQ(count[0.5], 6);
  EXPECT_EQ(count[0.125], 6);
  EXPECT_EQ(count[-0.0625], 12);
}

TEST(Butterfly, LinearPrecisionAtExtraordinaryVertices) {
  for (int K : {3, 4, 5, 7, 8, 12}) {
    SCOPED_TRACE(K);
    fixtures::Mesh m = fan(K);
    // Any linear height is reproduced too: z = 0.3 x - 0.2 y + 1.
    for (Vec3& p : m.positions) p[2] = 0.3 * p[0] - 0.2 * p[1] + 1.0;
    const Level L = make_level(m);
    for (int j = 0; j < K; ++j) {
      const Vec3 p = edge_point(L, 0, 1 + j);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c], 0.5 * (m.positions[0][c] + m.positions[1 + j][c]), 1e-12);
    }
  }
}

TEST(Butterfly, ExtraordinaryStencilWeightsByHand) {
  // Lift rim vertex j of a flat fan: the point of edge (centre, rim 0) rises by s_j.
  const std::map<int, std::vector<double>> expected = {
      {3, {5.0 / 12, -1.0 / 12, -1.0 / 12}},
      {4, {3.0 / 8, 0.0, -1.0 / 8, 0.0}},
      {5, {0.35, 0.0309017, -0.0809017, -0.0809017, 0.0309017}},
  };
  for (const auto& [K, s] : expected)
    for (int j = 0; j < K; ++j) {
      fixtures::Mesh m = fan(K);
      m.positions[1 + j][2] = 1.0;
      const Level L = make_level(m);
      EXPECT_NEAR(edge_point(L, 0, 1)[2], s[j], 1e-7) << "K " << K << " j " << j;
    }
  // The centre itself weighs 3/4.
  fixtures::Mesh m = fan(7);
  m.positions[0][2] = 1.0;
  EXPECT_NEAR(edge_point(make_level(m), 0, 3)[2], 0.75, 1e-12);
}

TEST(Butterfly, BothEndpointsExtraordinaryAverage) {
  // Icosahedron: every vertex has valence 5, so every edge point is the mean of two K = 5 stencils.
  const fixtures::Mesh ico = fixtures::icosahedron();
  const Level L = make_level(ico);
  // Independent stencil: neighbours of v sorted by angle in v's tangent plane, starting at w.
  auto stencil = [&](int32_t v, int32_t w) {
    std::vector<int32_t> nb;
    for (const Triangle& t : ico.faces)
      for (int k = 0; k < 3; ++k)
        if (t[k] == v) nb.push_back(t[(k + 1) % 3]);
    const Vec3 n = ico.positions[v];
    auto sub = [](Vec3 a, Vec3 b) { return Vec3{a[0] - b[0], a[1] - b[1], a[2] - b[2]}; };
    auto cross = [](Vec3 a, Vec3 b) { return Vec3{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; };
    auto dot = [](Vec3 a, Vec3 b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
    const Vec3 x = sub(ico.positions[w], ico.positions[v]), y = cross(n, x);
    auto angle = [&](int32_t u) {
      const Vec3 d = sub(ico.positions[u], ico.positions[v]);
      double a = std::atan2(dot(d, y), dot(d, x));
      return a < -1e-9 ? a + 2 * M_PI : std::max(a, 0.0);
    };
    std::sort(nb.begin(), nb.end(), [&](int32_t p, int32_t q) { return angle(p) < angle(q); });
    Vec3 p{};
    for (int c = 0; c < 3; ++c) p[c] = 0.75 * ico.positions[v][c];
    for (int j = 0; j < 5; ++j) {
      const double s = (0.25 + std::cos(2 * M_PI * j / 5) + 0.5 * std::cos(4 * M_PI * j / 5)) / 5;
      for (int c = 0; c < 3; ++c) p[c] += s * ico.positions[nb[j]][c];
    }
    return p;
  };
  for (auto [a, b] : std::vector<std::pair<int32_t, int32_t>>{{0, 11}, {3, 9}, {7, 6}}) {
    const Vec3 got = edge_point(L, a, b), pa = stencil(a, b), pb = stencil(b, a);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], 0.5 * (pa[c] + pb[c]), 1e-12);
  }
}

TEST(Butterfly, BoundaryFourPointRuleReproducesCubic) {
  // Bottom row of a lattice strip lies on z = f(x), a cubic; its edge points must lie on it too.
  fixtures::Mesh m = fixtures::lattice(12, 3);
  auto f = [](double x) { return 0.02 * x * x * x - 0.3 * x * x + 0.5 * x + 1.0; };
  for (int i = 0; i <= 12; ++i) m.positions[i][2] = f(m.positions[i][0]);
  const Level L = make_level(m);
  for (int i = 1; i + 2 <= 12; ++i) {  // edges (i, i+1) with both outer neighbours on the same row
    const Vec3 p = edge_point(L, i, i + 1);
    EXPECT_NEAR(p[0], i + 0.5, 1e-12);
    EXPECT_NEAR(p[2], f(i + 0.5), 1e-12);
  }
}

TEST(Butterfly, CreaseRuleFollowsUnevenlySpacedCircle) {
  // Row 1 of a lattice strip is a feature line lying on a circle of radius 5 (in x, z), its vertices
  // spaced unevenly (steps alternating 0.1 and 0.3 radians) as a remeshed rim's are: the crease's
  // edge points stay on the circle, as the classic (-1, 9, 9, -1) / 16 weights would not.
  fixtures::Mesh m = fixtures::lattice(12, 2);
  const double R = 5.0;
  double theta = -1.0;
  std::vector<double> angle;
  for (int i = 0; i <= 12; ++i, theta += (i % 2 ? 0.1 : 0.3)) {
    Vec3& p = m.positions[13 + i];
    angle.push_back(theta);
    p[0] = R * std::sin(theta);
    p[2] = R * std::cos(theta) - R;
  }
  Level L = make_level(m);
  L.creases.assign(L.faces.size(), {0, 0, 0});
  for (size_t f = 0; f < L.faces.size(); ++f)
    for (int e = 0; e < 3; ++e) {
      const int32_t a = L.faces[f][e], b = L.faces[f][(e + 1) % 3];
      if (a >= 13 && a <= 25 && b >= 13 && b <= 25) L.creases[f][e] = 1;  // both sides of the row's edges
    }
  L.corner_vertices.assign(L.positions.size(), 0);
  double worst_chordal = 0, worst_uniform = 0;
  for (int i = 1; i + 2 <= 12; ++i) {
    const Vec3 p = edge_point(L, 13 + i, 14 + i);
    worst_chordal = std::max(worst_chordal, std::abs(std::hypot(p[0], p[2] + R) - R));
    const Vec3 &q0 = m.positions[12 + i], &p0 = m.positions[13 + i];
    const Vec3 &p1 = m.positions[14 + i], &q1 = m.positions[15 + i];
    Vec3 u{};
    for (int c = 0; c < 3; ++c) u[c] = (9 * (p0[c] + p1[c]) - q0[c] - q1[c]) / 16;
    worst_uniform = std::max(worst_uniform, std::abs(std::hypot(u[0], u[2] + R) - R));
    EXPECT_NEAR(p[1], m.positions[13 + i][1], 1e-12);  // stays in the row's plane
  }
  EXPECT_LT(worst_chordal, 2e-4 * R);
  EXPECT_GT(worst_uniform, 10 * worst_chordal);
}

TEST(Butterfly, CreaseRuleOnEvenSpacingIsTheFourPointRule) {
  // Evenly spaced along a circle (equal chords), the chordal rule is Dyn, Levin and Gregory's.
  fixtures::Mesh m = fixtures::lattice(12, 2);
  for (int i = 0; i <= 12; ++i) {
    const double theta = 0.15 * (i - 6);
    m.positions[13 + i][0] = 5 * std::sin(theta);
    m.positions[13 + i][2] = 5 * std::cos(theta) - 5;
  }
  Level L = make_level(m);
  L.creases.assign(L.faces.size(), {0, 0, 0});
  for (size_t f = 0; f < L.faces.size(); ++f)
    for (int e = 0; e < 3; ++e) {
      const int32_t a = L.faces[f][e], b = L.faces[f][(e + 1) % 3];
      if (a >= 13 && a <= 25 && b >= 13 && b <= 25) L.creases[f][e] = 1;
    }
  L.corner_vertices.assign(L.positions.size(), 0);
  for (int i = 1; i + 2 <= 12; ++i) {
    const Vec3 p = edge_point(L, 13 + i, 14 + i);
    const Vec3 &q0 = m.positions[12 + i], &p0 = m.positions[13 + i];
    const Vec3 &p1 = m.positions[14 + i], &q1 = m.positions[15 + i];
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c], (9 * (p0[c] + p1[c]) - q0[c] - q1[c]) / 16, 1e-12);
  }
}

TEST(SurfaceHierarchy, ColoursAlternateAtEveryLevelAndChecksPass) {
  const fixtures::Mesh m = fixtures::octasphere(4);
  const SurfaceHierarchy s = build_surface_hierarchy(m.positions, m.faces, 4, 300, 0, TwoColourable::Auto);
  ASSERT_TRUE(s.remesh.stats.two_colourable);
  const std::vector<std::string> problems = check_hierarchy(s.hierarchy);
  EXPECT_TRUE(problems.empty()) << problems.front();
  ASSERT_EQ(s.hierarchy.level_count(), 4);
  EXPECT_TRUE(s.hierarchy.has_parity());
  for (int k = 0; k < 4; ++k) {
    const Level& L = s.hierarchy.levels[k];
    if (k > 0) {
      EXPECT_EQ(L.face_count(), 4 * s.hierarchy.levels[k - 1].face_count());
    }
    for (int32_t f = 0; f < L.face_count(); ++f)
      for (int32_t t : L.twins[f]) {
        if (t != kNone) {
          ASSERT_NE(L.parity[f], L.parity[t / 3]) << "level " << k;
        }
      }
    const Topology topo = mesh_topology(L.positions, L.faces);
    EXPECT_EQ(topo.genus, 0);
    EXPECT_EQ(topo.components, 1);
  }
}

TEST(SurfaceHierarchy, UncolouredAndBoundaryCasesPassChecks) {
  const fixtures::Mesh t = fixtures::torus(40, 16);
  const SurfaceHierarchy a = build_surface_hierarchy(t.positions, t.faces, 3, 500, 1, TwoColourable::Off);
  EXPECT_FALSE(a.hierarchy.has_parity());
  EXPECT_TRUE(check_hierarchy(a.hierarchy).empty());
  EXPECT_EQ(mesh_topology(a.hierarchy.levels[2].positions, a.hierarchy.levels[2].faces).genus, 1);
  const fixtures::Mesh c = fixtures::cylinder(30, 12);
  const SurfaceHierarchy b = build_surface_hierarchy(c.positions, c.faces, 3, 400, 0, TwoColourable::Auto);
  EXPECT_TRUE(check_hierarchy(b.hierarchy).empty());
  EXPECT_TRUE(b.hierarchy.has_parity());
  EXPECT_EQ(mesh_topology(b.hierarchy.levels[2].positions, b.hierarchy.levels[2].faces).boundary_loops, 2);
  EXPECT_THROW(build_surface_hierarchy(c.positions, c.faces, 0, 400, 0, TwoColourable::Auto), InputError);
  EXPECT_THROW(build_surface_hierarchy(c.positions, c.faces, 3, 2, 0, TwoColourable::Auto), InputError);
}

TEST(SurfaceHierarchy, ShippedMeshSpot) {
  const std::string path = fixtures::test_data_dir() + "/meshes/spot.obj";  // tests/data: always there
  const fixtures::Mesh m = fixtures::read_mesh(path);
  ASSERT_EQ(m.faces.size(), 5856u) << path;
  const SurfaceHierarchy s = build_surface_hierarchy(m.positions, m.faces, 4, 1000, 0, TwoColourable::Auto);
  const std::vector<std::string> problems = check_hierarchy(s.hierarchy);
  EXPECT_TRUE(problems.empty()) << (problems.empty() ? "" : problems.front());
  EXPECT_TRUE(s.hierarchy.has_parity());
}
