// Ordered neighbourhoods (§5.1, Figure 6; docs/design.md "Neighbourhoods") on the triangular lattice.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "surfsynth/base/errors.hpp"
#include "surfsynth/image/image_grid.hpp"
#include "surfsynth/synthesis/neighbourhood.hpp"

using namespace surfsynth;

namespace {

// Faces at vertex-adjacency distance 1 and 2 from f, computed independently of the walks.
std::pair<std::set<int32_t>, std::set<int32_t>> vertex_rings(const Level& level, int32_t f) {
  std::vector<std::vector<int32_t>> faces_of(level.positions.size());
  for (int32_t g = 0; g < level.face_count(); ++g)
    for (int32_t v : level.faces[g]) faces_of[v].push_back(g);
  auto around = [&](const std::set<int32_t>& from) {
    std::set<int32_t> out;
    for (int32_t g : from)
      for (int32_t v : level.faces[g])
        for (int32_t h : faces_of[v]) out.insert(h);
    return out;
  };
  std::set<int32_t> ring1 = around({f});
  ring1.erase(f);
  std::set<int32_t> ring2 = around(ring1);
  ring2.erase(f);
  for (int32_t g : ring1) ring2.erase(g);
  return {ring1, ring2};
}

}  // namespace

TEST(Neighbourhood, LatticeNeighbourhoodsAreExactlyVertexRingsOneAndTwo) {
  const Hierarchy h = build_lattice_hierarchy(48, 2);
  const Level& level = h.levels[1];
  const Neighbourhoods large = build_neighbourhoods(level, kLargeNeighbourhood);
  const Neighbourhoods small = build_neighbourhoods(level, kSmallNeighbourhood);
  const auto eligible = eligible_faces(level, large);
  int checked = 0;
  for (int32_t f = 0; f < level.face_count(); ++f) {
    if (!eligible[f]) continue;
    ++checked;
    const auto [ring1, ring2] = vertex_rings(level, f);
    std::set<int32_t> all(large.of(f), large.of(f) + 36);
    EXPECT_EQ(all.size(), 36u);
    std::set<int32_t> expected = ring1;
    expected.insert(ring2.begin(), ring2.end());
    EXPECT_EQ(all, expected);
    EXPECT_EQ(std::set<int32_t>(small.of(f), small.of(f) + 12), ring1);
    // The 12-stencil is the first 4 entries of each block of the 36-stencil.
    for (int s = 0; s < 3; ++s)
      for (int q = 0; q < 4; ++q) EXPECT_EQ(small.of(f)[s * 4 + q], large.of(f)[s * 12 + q]);
  }
  EXPECT_GT(checked, 500);
}

TEST(Neighbourhood, RotatingByOneBlockIsA120DegreeRotation) {
  const Hierarchy h = build_lattice_hierarchy(48, 2);
  const Level& level = h.levels[1];
  const Neighbourhoods n = build_neighbourhoods(level, kLargeNeighbourhood);
  const auto eligible = eligible_faces(level, n);
  const double c = std::cos(-2 * M_PI / 3), s = std::sin(-2 * M_PI / 3);  // clockwise
  for (int32_t f = 0; f < level.face_count(); ++f) {
    if (!eligible[f]) continue;
    const Vec3& o = level.centroids[f];
    for (int q = 0; q < 36; ++q) {
      const Vec3& a = level.centroids[n.rotated(f, 0, q)];
      const Vec3& b = level.centroids[n.rotated(f, 1, q)];
      const double x = o[0] + c * (a[0] - o[0]) - s * (a[1] - o[1]);
      const double y = o[1] + s * (a[0] - o[0]) + c * (a[1] - o[1]);
      ASSERT_NEAR(x, b[0], 1e-9);
      ASSERT_NEAR(y, b[1], 1e-9);
    }
    // a1, b1, c1 are the three edge neighbours.
    for (int sector = 0; sector < 3; ++sector)
      EXPECT_EQ(n.of(f)[sector * 12], level.twins[f][kSectorEdge[sector]] / 3);
  }
}

TEST(Neighbourhood, WalksOffTheMeshAreWildcardsAndNotEligible) {
  const Hierarchy h = build_lattice_hierarchy(24, 2);
  const Level& level = h.levels[0];
  const Neighbourhoods n = build_neighbourhoods(level, kSmallNeighbourhood);
  const auto eligible = eligible_faces(level, n);
  int missing = 0;
  for (int32_t f = 0; f < level.face_count(); ++f) {
    bool any_missing = false;
    for (int q = 0; q < 12; ++q) any_missing |= n.of(f)[q] == kNone;
    missing += any_missing;
    if (any_missing) {
      EXPECT_FALSE(eligible[f]);
    }
  }
  EXPECT_GT(missing, 0);
}

TEST(Neighbourhood, RowsForChosenFacesEqualTheWholeLevels) {
  const Hierarchy h = build_lattice_hierarchy(24, 2);
  const Level& level = h.levels[1];
  const Neighbourhoods all = build_neighbourhoods(level, kLargeNeighbourhood);
  const std::vector<int32_t> chosen = {level.face_count() - 1, 0, 17, 17, level.face_count() / 2};
  const Neighbourhoods some = build_neighbourhoods(level, kLargeNeighbourhood, chosen);
  ASSERT_EQ(some.faces.size(), chosen.size() * kLargeNeighbourhood);
  for (size_t t = 0; t < chosen.size(); ++t)
    for (int q = 0; q < kLargeNeighbourhood; ++q) EXPECT_EQ(some.of(int32_t(t))[q], all.of(chosen[t])[q]) << t;
  EXPECT_THROW(build_neighbourhoods(level, kLargeNeighbourhood, std::vector<int32_t>{level.face_count()}), InputError);
}

TEST(Neighbourhood, EligibleCountsMatchTheNotes) {
  const Hierarchy h = build_lattice_hierarchy(128, 4);
  const int expected[4] = {216, 1040, 5336, 23912};  // design.md "Neighbourhoods", strict rule
  for (int k = 0; k < 4; ++k) {
    const auto e = eligible_faces(h.levels[k], build_neighbourhoods(h.levels[k], neighbourhood_size(k)));
    EXPECT_EQ(std::count(e.begin(), e.end(), 1), expected[k]) << k;
  }
}
