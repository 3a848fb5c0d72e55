// Repairing messy meshes where the repair is unambiguous (mesh_repair.hpp): what each repair makes,
// that the result passes the strict check, and what stays an error.
#include <gtest/gtest.h>

#include <cmath>

#include "surfsynth/base/errors.hpp"
#include "surfsynth/mesh/mesh_repair.hpp"

using namespace surfsynth;

namespace {

// Three triangles on edge (0, 1): two stay one sheet, the third gets copies of the edge's ends.
TEST(MeshRepair, NonManifoldEdgeSplitsIntoSheets) {
  const std::vector<Vec3> v{{0, 0, 0}, {0, 0, 1}, {1, 0, 0.5}, {-0.5, 0.8, 0.5}, {-0.5, -0.8, 0.5}};
  const std::vector<Triangle> f{{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  const RepairedMesh r = repair_mesh(v, f);
  EXPECT_EQ(r.repairs.nonmanifold_edges, 1);
  EXPECT_EQ(r.repairs.split_vertices, 2);
  ASSERT_EQ(r.faces.size(), 3u);
  EXPECT_EQ(r.positions.size(), 7u);
  // The third page has copies of vertices 0 and 1 of its own.
  EXPECT_NE(r.faces[2][0], r.faces[0][0]);
  EXPECT_NE(r.faces[2][1], r.faces[0][1]);
  EXPECT_EQ(r.input_vertex[r.faces[2][0]], 0);
  EXPECT_EQ(r.input_vertex[r.faces[2][1]], 1);
  EXPECT_EQ(r.input_vertex[r.faces[2][2]], 4);
  const InputMesh m = validate_mesh(r.positions, r.faces);  // manifold now
  EXPECT_EQ(m.faces.size(), 3u);
}

// A grid whose middle column is doubled (a split seam) welds back into one sheet.
TEST(MeshRepair, SplitSeamWelds) {
  std::vector<Vec3> v;
  std::vector<Triangle> f;
  for (int j = 0; j <= 4; ++j)
    for (int i = 0; i <= 4; ++i) v.push_back({double(i), double(j), 0.0});
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      const int32_t a = j * 5 + i;
      f.push_back({a, a + 1, a + 6});
      f.push_back({a, a + 6, a + 5});
    }
  const size_t grid_vertices = v.size();
  std::vector<int32_t> copy(v.size(), -1);
  for (Triangle& t : f) {
    const double cx = (v[t[0]][0] + v[t[1]][0] + v[t[2]][0]) / 3;
    for (int32_t& i : t)
      if (cx > 2 && v[i][0] == 2.0) {  // faces right of x = 2 use copies of its vertices
        if (copy[i] < 0) copy[i] = int32_t(v.size()), v.push_back(v[i]);
        i = copy[i];
      }
  }
  MeshRepairs repairs;
  const InputMesh m = repair_and_validate(v, f, &repairs);
  EXPECT_EQ(repairs.welded_vertices, 5);
  EXPECT_EQ(m.positions.size(), grid_vertices);
}

TEST(MeshRepair, DropsSliversRepeatsAndCollapsedFaces) {
  std::vector<Vec3> v{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 0, 0}};
  const std::vector<Triangle> f{{0, 1, 2}, {1, 3, 2}, {2, 1, 0}, {0, 1, 4}, {3, 3, 2}};
  const RepairedMesh r = repair_mesh(v, f);
  EXPECT_EQ(r.repairs.duplicate_faces, 1);   // (2, 1, 0) repeats (0, 1, 2)
  EXPECT_EQ(r.repairs.degenerate_faces, 1);  // (0, 1, 4) is a line
  EXPECT_EQ(r.repairs.collapsed_faces, 1);   // (3, 3, 2)
  EXPECT_EQ(r.input_face, (std::vector<int32_t>{0, 1}));
}

TEST(MeshRepair, BowTieGetsTwoFans) {
  const std::vector<Vec3> v{{0, 0, 0}, {1, 1, 0}, {1, -1, 0}, {-1, 1, 0}, {-1, -1, 0}};
  const std::vector<Triangle> f{{0, 2, 1}, {0, 3, 4}};
  const RepairedMesh r = repair_mesh(v, f);
  EXPECT_EQ(r.repairs.split_vertices, 1);
  EXPECT_NE(r.faces[0][0], r.faces[1][0]);
  EXPECT_EQ(r.input_vertex[r.faces[1][0]], 0);
}

TEST(MeshRepair, WhatCannotBeRepairedStaysAnError) {
  const std::vector<Vec3> line{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  EXPECT_THROW(repair_mesh(line, {{0, 1, 2}}), InputError);
  const std::vector<Vec3> nan{{0, 0, 0}, {1, 0, 0}, {0, NAN, 0}};
  EXPECT_THROW(repair_mesh(nan, {{0, 1, 2}}), InputError);
  EXPECT_THROW(repair_mesh(line, {{0, 1, 7}}), InputError);
}

}  // namespace
