// Validation at the edge (docs/design.md "Mesh repair"): every rejection names what and where.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "surface_fixtures.hpp"
#include "surfsynth/base/errors.hpp"
#include "surfsynth/mesh/mesh_input.hpp"
#include "surfsynth/mesh/mesh_stats.hpp"
#include "surfsynth/mesh/surface_mesh.hpp"

using namespace surfsynth;

namespace {

// Runs f, expects an InputError whose message contains every one of `parts`.
template <class F>
void expect_input_error(F&& f, std::initializer_list<const char*> parts) {
  try {
    f();
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    for (const char* p : parts) EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}

fixtures::Mesh two_triangles() {
  return {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}, {{0, 1, 2}, {1, 3, 2}}};
}

// A Moebius strip of n quads (non-orientable, one boundary loop).
fixtures::Mesh moebius(int n) {
  fixtures::Mesh m;
  for (int i = 0; i < n; ++i)
    for (double w : {0.3, -0.3}) {
      const double u = 2 * M_PI * i / n;
      m.positions.push_back({(1 + w * std::cos(u / 2)) * std::cos(u), (1 + w * std::cos(u / 2)) * std::sin(u),
                             w * std::sin(u / 2)});
    }
  for (int i = 0; i < n; ++i) {
    const int32_t a = 2 * i, b = 2 * i + 1;
    const int32_t na = i + 1 < n ? 2 * (i + 1) : 1, nb = i + 1 < n ? 2 * (i + 1) + 1 : 0;  // the twist
    m.faces.push_back({a, b, nb});
    m.faces.push_back({a, nb, na});
  }
  return m;
}

}  // namespace

TEST(MeshInput, AcceptsCleanMeshAndKeepsFaces) {
  const fixtures::Mesh m = fixtures::octasphere(2);
  const InputMesh in = validate_mesh(m.positions, m.faces);
  EXPECT_EQ(in.faces, m.faces);
  EXPECT_EQ(in.positions, m.positions);
  EXPECT_TRUE(in.notes.empty());
  const SurfaceMesh om = to_surface_mesh(in.positions, in.faces);
  EXPECT_EQ(om.n_faces(), m.faces.size());
  EXPECT_EQ(om.n_vertices(), m.positions.size());
}

TEST(MeshInput, IgnoresUnreferencedVerticesAndAllowsComponentsAndBoundaries) {
  fixtures::Mesh m = fixtures::lattice(3, 2);
  fixtures::Mesh s = fixtures::octasphere(1);
  const int32_t off = int32_t(m.positions.size()) + 2;
  m.positions.push_back({9, 9, 9});
  m.positions.push_back({std::nan(""), 0, 0});  // unreferenced: its NaN does not matter
  for (auto p : s.positions) m.positions.push_back({p[0] + 5, p[1], p[2]});
  for (auto f : s.faces) m.faces.push_back({f[0] + off, f[1] + off, f[2] + off});
  const InputMesh in = validate_mesh(m.positions, m.faces);
  EXPECT_EQ(in.positions.size(), m.positions.size() - 2);
  EXPECT_EQ(in.input_vertex[off - 2], off);
  ASSERT_EQ(in.notes.size(), 1u);
  EXPECT_NE(in.notes[0].find("2 unreferenced"), std::string::npos);
  const Topology t = mesh_topology(in.positions, in.faces);
  EXPECT_EQ(t.components, 2);
  EXPECT_EQ(t.boundary_loops, 1);
  EXPECT_EQ(t.genus, 0);
}

TEST(MeshInput, RejectsEmpty) {
  expect_input_error([] { validate_mesh({}, {}); }, {"empty"});
  expect_input_error([] { validate_mesh({{0, 0, 0}}, {}); }, {"empty"});
}

TEST(MeshInput, RejectsBadIndices) {
  fixtures::Mesh m = two_triangles();
  m.faces[1][2] = 4;
  expect_input_error([&] { validate_mesh(m.positions, m.faces); }, {"face 1", "vertex 4"});
  m.faces[1][2] = -1;
  expect_input_error([&] { validate_mesh(m.positions, m.faces); }, {"face 1", "-1"});
  m = two_triangles();
  m.faces[1] = {1, 3, 1};
  expect_input_error([&] { validate_mesh(m.positions, m.faces); }, {"face 1", "repeats"});
}

TEST(MeshInput, RejectsNonFiniteCoordinates) {
  fixtures::Mesh m = two_triangles();
  m.positions[3][1] = std::numeric_limits<double>::infinity();
  expect_input_error([&] { validate_mesh(m.positions, m.faces); }, {"vertex 3", "face 1", "NaN or infinite"});
  m.positions[3][1] = std::nan("");
  expect_input_error([&] { validate_mesh(m.positions, m.faces); }, {"vertex 3", "face 1"});
}

TEST(MeshInput, RejectsDegenerateAndDuplicateFaces) {
  fixtures::Mesh m = two_triangles();
  m.positions[3] = {0.5, 0.5, 0};  // on the line from vertex 1 to vertex 2: face 1 collinear
  expect_input_error([&] { validate_mesh(m.positions, m.faces); }, {"face 1", "zero area"});
  m = two_triangles();
  m.faces.push_back({2, 0, 1});
  expect_input_error([&] { validate_mesh(m.positions, m.faces); }, {"face 2", "duplicate", "face 0"});
}

TEST(MeshInput, RejectsNonManifoldEdge) {
  fixtures::Mesh m = two_triangles();
  m.positions.push_back({0.5, 0.5, 1});
  m.faces.push_back({1, 2, 4});  // third face on edge (1, 2)
  expect_input_error([&] { validate_mesh(m.positions, m.faces); }, {"face 2", "non-manifold edge", "(1, 2)"});
}

TEST(MeshInput, RejectsNonManifoldVertex) {
  // Two triangles touching only at vertex 0 (a bow tie), plus a proper neighbour of the first.
  fixtures::Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}, {0, 1, 0}};
  m.faces = {{0, 1, 2}, {0, 2, 5}, {0, 3, 4}};
  expect_input_error([&] { validate_mesh(m.positions, m.faces); }, {"face 2", "vertex 0", "non-manifold vertex", "2 fans"});
  // Two closed cones sharing their apex: every edge is manifold, the apex is not.
  fixtures::Mesh c = fixtures::octasphere(0);
  const int32_t n = int32_t(c.positions.size());
  for (auto p : fixtures::octasphere(0).positions) c.positions.push_back({p[0] + 2, p[1], p[2]});
  for (auto f : fixtures::octasphere(0).faces) {
    Triangle g{f[0] + n, f[1] + n, f[2] + n};
    for (int32_t& v : g)
      if (v == n + 1) v = 0;  // glue vertex (-1, 0, 0) of the second octahedron onto (1, 0, 0) of the first
    c.faces.push_back(g);
  }
  expect_input_error([&] { validate_mesh(c.positions, c.faces); }, {"vertex 0", "non-manifold vertex"});
}

TEST(MeshInput, RepairsInconsistentOrientation) {
  fixtures::Mesh m = fixtures::octasphere(1);
  std::swap(m.faces[5][1], m.faces[5][2]);
  std::swap(m.faces[17][0], m.faces[17][1]);
  const InputMesh in = validate_mesh(m.positions, m.faces);
  ASSERT_EQ(in.notes.size(), 1u);
  EXPECT_NE(in.notes[0].find("flipped 2 faces"), std::string::npos) << in.notes[0];
  Level level;
  level.positions = in.positions;
  level.faces = in.faces;
  EXPECT_NO_THROW(complete_level(level));  // consistent now
  // Agreeing with face 0 means the original outward orientation comes back.
  const fixtures::Mesh ref = fixtures::octasphere(1);
  for (size_t f = 0; f < ref.faces.size(); ++f) {
    Triangle a = in.faces[f], b = ref.faces[f];
    while (a[0] != b[0]) std::rotate(a.begin(), a.begin() + 1, a.end());
    EXPECT_EQ(a, b) << "face " << f;
  }
}

TEST(MeshInput, RejectsNonOrientable) {
  const fixtures::Mesh m = moebius(8);
  expect_input_error([&] { validate_mesh(m.positions, m.faces); }, {"non-orientable", "face"});
}

TEST(MeshInput, SurfaceMeshRoundTrip) {
  const fixtures::Mesh m = fixtures::cylinder(10, 4);
  const SurfaceMesh om = to_surface_mesh(m.positions, m.faces);
  std::vector<Vec3> p;
  std::vector<Triangle> f;
  from_surface_mesh(om, p, f);
  EXPECT_EQ(p, m.positions);
  ASSERT_EQ(f.size(), m.faces.size());
  for (size_t i = 0; i < f.size(); ++i) {
    Triangle a = f[i];
    while (a[0] != m.faces[i][0]) std::rotate(a.begin(), a.begin() + 1, a.end());
    EXPECT_EQ(a, m.faces[i]);
  }
}
