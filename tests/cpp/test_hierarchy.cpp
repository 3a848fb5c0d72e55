// The hierarchy type on tiny hand-built triangulations.
#include <gtest/gtest.h>

#include "surfsynth/base/errors.hpp"
#include "surfsynth/hierarchy/hierarchy.hpp"

using namespace surfsynth;

namespace {

Level square() {  // two triangles sharing the diagonal 0-2
  Level l;
  l.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  l.faces = {{0, 1, 2}, {0, 2, 3}};
  return l;
}

}  // namespace

TEST(Hierarchy, CompleteLevelFindsTwinsAreasAndBoundary) {
  Level l = square();
  complete_level(l);
  EXPECT_EQ(l.twins[0][2], 3 * 1 + 0);  // edge 2->0 of face 0 is edge 0->2 of face 1
  EXPECT_EQ(l.twins[1][0], 3 * 0 + 2);
  EXPECT_EQ(l.twins[0][0], kNone);
  EXPECT_DOUBLE_EQ(l.areas[0], 0.5);
  EXPECT_EQ(l.boundary_vertices, (std::vector<uint8_t>{1, 1, 1, 1}));
  EXPECT_TRUE(parity_by_bfs(l));
  EXPECT_NE(l.parity[0], l.parity[1]);
}

TEST(Hierarchy, RejectsNonManifoldAndMisorientedEdges) {
  Level fan = square();
  fan.positions.push_back({0.5, 0.5, 1});
  fan.faces.push_back({0, 2, 4});  // a third face on edge 0-2
  EXPECT_THROW(complete_level(fan), InputError);
  Level flipped = square();
  flipped.faces[1] = {0, 3, 2};  // uses 0->2? no: 3->2 and 2->0: same direction as face 0's 2->0
  EXPECT_THROW(complete_level(flipped), InputError);
  Level out_of_range = square();
  out_of_range.faces[1] = {0, 2, 9};
  EXPECT_THROW(complete_level(out_of_range), InputError);
}

TEST(Hierarchy, BfsDetectsAnOddCycle) {
  // A closed tetrahedron has valence-3 vertices: its dual graph (K4) is not bipartite.
  Level t;
  t.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  t.faces = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  complete_level(t);
  EXPECT_FALSE(parity_by_bfs(t));
  EXPECT_FALSE(t.has_parity());
}
