// Source coordinates, coherent proposals and k-coherence sets on the triangular lattice, where the
// exact answers are known: the lattice copied onto itself (identity sources) and relabelled copies of
// it (every face's vertices cyclically shifted, so that each copy needs a rotation).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "surfsynth/synthesis/coherent/coherence_sets.hpp"
#include "surfsynth/image/image_grid.hpp"
#include "surfsynth/synthesis/neighbourhood.hpp"
#include "surfsynth/synthesis/source_coordinates.hpp"

using namespace surfsynth;

namespace {

Sources identity_sources(const Level& level) {
  Sources s;
  s.id.resize(level.faces.size());
  s.rotation.assign(level.faces.size(), 0);
  for (int32_t f = 0; f < level.face_count(); ++f) s.id[f] = f;
  return s;
}

// The level with face f's vertices shifted by shift[f]: new local vertex v is old vertex v + shift[f],
// so the face copies its old self with rotation shift[f]. Children slots follow the vertices.
Level relabelled(const Level& level, const std::vector<int>& shift) {
  Level out;
  out.positions = level.positions;
  out.faces.resize(level.faces.size());
  for (int32_t f = 0; f < level.face_count(); ++f)
    for (int v = 0; v < 3; ++v) out.faces[f][v] = level.faces[f][(v + shift[f]) % 3];
  complete_level(out);
  if (!level.children.empty()) {
    out.children.resize(level.children.size());
    for (int32_t f = 0; f < level.face_count(); ++f) {
      out.children[f][kCentre] = level.children[f][kCentre];
      for (int v = 0; v < 3; ++v) out.children[f][1 + v] = level.children[f][1 + (v + shift[f]) % 3];
    }
  }
  return out;
}

std::vector<int> random_shifts(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<int> s(n);
  for (int& x : s) x = int(rng() % 3);
  return s;
}

}  // namespace

TEST(SourceCoordinates, WalkBackUndoesEveryWalkOnTheLattice) {
  const Hierarchy h = build_lattice_hierarchy(32, 1);
  const Level& level = h.levels[0];
  int checked = 0;
  for (int32_t f = 0; f < level.face_count(); ++f)
    for (int e = 0; e < 3; ++e)
      for (int c = 0; c < 12; ++c) {
        const int32_t there = walk_halfedge(level, f, e, sector_code(c));
        if (there == kNone) continue;
        EXPECT_EQ(there / 3, walk(level, f, e, sector_code(c)));
        EXPECT_EQ(walk_back(level, there, sector_code(c)), 3 * f + e) << "face " << f << " code " << c;
        ++checked;
      }
  EXPECT_GT(checked, 1000);
}

TEST(SourceCoordinates, IdentityCopyIsFullyCoherentAndProposesItself) {
  const Hierarchy h = build_lattice_hierarchy(32, 1);
  const Level& level = h.levels[0];
  const Sources s = identity_sources(level);
  EXPECT_DOUBLE_EQ(coherence(level, level, s), 1.0);
  for (int32_t f = 0; f < level.face_count(); ++f)
    for (int e = 0; e < 3; ++e)
      for (int c = 0; c < kRingOneCodes; ++c) {
        const Proposal p = coherent_proposal(level, level, s, f, e, sector_code(c));
        if (p.id == kNone) continue;
        EXPECT_EQ(p.id, f);
        EXPECT_EQ(p.rotation, 0);
      }
}

TEST(SourceCoordinates, RelabelledCopyNeedsExactlyTheRotationOfItsLabels) {
  const Hierarchy h = build_lattice_hierarchy(32, 1);
  const Level& lattice = h.levels[0];
  const std::vector<int> shift = random_shifts(lattice.faces.size(), 7);
  const Level surface = relabelled(lattice, shift);
  Sources s = identity_sources(lattice);
  for (int32_t f = 0; f < lattice.face_count(); ++f) s.rotation[f] = int8_t(shift[f]);
  EXPECT_DOUBLE_EQ(coherence(surface, lattice, s), 1.0);
  int proposals = 0;
  for (int32_t f = 0; f < surface.face_count(); ++f)
    for (int e = 0; e < 3; ++e)
      for (int c = 0; c < kRingOneCodes; ++c) {
        const Proposal p = coherent_proposal(surface, lattice, s, f, e, sector_code(c));
        if (p.id == kNone) continue;
        ++proposals;
        EXPECT_EQ(p.id, f);
        EXPECT_EQ(p.rotation, shift[f]);
      }
  EXPECT_GT(proposals, 4 * surface.face_count());
  // A wrong rotation anywhere breaks coherence at that face's interior edges.
  s.rotation[100] = int8_t((s.rotation[100] + 1) % 3);
  EXPECT_LT(coherence(surface, lattice, s), 1.0);
}

TEST(SourceCoordinates, ChildrenOfARotatedCopyAreRotatedCopiesOfTheChildren) {
  const Hierarchy h = build_lattice_hierarchy(32, 2);
  const std::vector<int> shift0 = random_shifts(h.levels[0].faces.size(), 3);
  const std::vector<int> shift1 = random_shifts(h.levels[1].faces.size(), 4);
  Level parent = relabelled(h.levels[0], shift0);
  const Level child = relabelled(h.levels[1], shift1);
  Sources s = identity_sources(h.levels[0]);
  for (int32_t f = 0; f < parent.face_count(); ++f) s.rotation[f] = int8_t(shift0[f]);
  const Sources children = inherit_sources(child_frames(parent, child), child_frames(h.levels[0], h.levels[1]), s);
  for (int32_t g = 0; g < child.face_count(); ++g) {
    EXPECT_EQ(children.id[g], g);
    EXPECT_EQ(children.rotation[g], shift1[g]) << "child " << g;
  }
}

TEST(SourceCoordinates, CornersAreTheSourcePixelsOfEachCorner) {
  const int32_t m = 32;
  const Hierarchy h = build_lattice_hierarchy(m, 1);
  const Level& lattice = h.levels[0];
  const std::vector<int> shift = random_shifts(lattice.faces.size(), 9);
  const Level surface = relabelled(lattice, shift);
  Sources s = identity_sources(lattice);
  for (int32_t f = 0; f < lattice.face_count(); ++f) s.rotation[f] = int8_t(shift[f]);
  SampleFrame frame;
  frame.scale = 2.0;
  frame.offset_x = 10.0;
  frame.offset_y = 3.0;
  const CornerCoordinates corners = source_corners(lattice, m, frame, s);
  for (int32_t f = 0; f < surface.face_count(); ++f)
    for (int c = 0; c < 3; ++c) {
      // Surface corner c is the lattice point it was relabelled from: pixel (X, m - Y), then the frame.
      const Vec3& p = surface.positions[surface.faces[f][c]];
      EXPECT_NEAR(corners[f][c][0], p[0] * 2.0 + 10.0, 1e-4);
      EXPECT_NEAR(corners[f][c][1], (m - p[1]) * 2.0 + 3.0, 1e-4);
    }
  // Grid 1 holds the sample rotated by 90 degrees: its point (u, v) is the original's (m - v, u).
  Sources rotated = s;
  for (int32_t& id : rotated.id) id += lattice.face_count();
  const CornerCoordinates turned = source_corners(lattice, m, SampleFrame{}, rotated);
  for (int32_t f = 0; f < surface.face_count(); ++f)
    for (int c = 0; c < 3; ++c) {
      const Vec3& p = surface.positions[surface.faces[f][c]];
      EXPECT_NEAR(turned[f][c][0], m - (m - p[1]), 1e-4);
      EXPECT_NEAR(turned[f][c][1], p[0], 1e-4);
    }
}

TEST(CoherenceSets, MembersOfAPeriodicSampleAreExactRepeats) {
  // Horizontal stripes with a period of 8 rows: every neighbourhood repeats 8 rows up and down, so
  // each candidate's best member matches it exactly; members are other candidates, in distance order.
  const int32_t m = 64;
  Hierarchy h = build_lattice_hierarchy(m, 1);
  const Level& level = h.levels[0];
  FaceValues values(level.faces.size());
  for (int32_t f = 0; f < level.face_count(); ++f) {
    const double y = level.centroids[f][1];
    const float v = float(0.5 + 0.5 * std::sin(2 * M_PI * y / 8.0));
    values[f] = {v, 1.0f - v, 0.25f};
  }
  const Neighbourhoods n = build_neighbourhoods(level, kLargeNeighbourhood);
  const EligibleFaces eligible = eligible_candidates(level, n);
  ASSERT_GT(eligible.per_grid(), 100);
  CoherenceSetOptions options;
  options.k = 4;
  options.leaves = 8;
  const CoherenceSets sets(n, eligible, {&values, &values}, options);
  std::vector<float> a(3 * n.size), b(3 * n.size);
  int exact = 0;
  CoherenceSets::Scratch scratch;
  EXPECT_EQ(sets.found(), 0);  // found when first asked for
  for (int32_t cand = 0; cand < eligible.count(); ++cand) {
    const int32_t face = eligible.faces[cand % eligible.per_grid()];
    double previous = -1;
    const CoherenceSets::Set set = sets.of(cand, scratch);
    const CoherenceSets::Set again = sets.of(cand, scratch);
    EXPECT_EQ(set.members, again.members);  // kept, not found twice
    for (int r = 0; r < sets.k(); ++r) {
      const int32_t other = set.members[r];
      ASSERT_NE(other, kNone);
      EXPECT_NE(other, cand);
      gather_rotated(n, face, values, set.rotations[r], a.data());
      gather_rotated(n, eligible.faces[other % eligible.per_grid()], values, 0, b.data());
      double d = 0;
      for (size_t i = 0; i < a.size(); ++i) d += (a[i] - b[i]) * (a[i] - b[i]);
      EXPECT_GE(d, previous - 1e-5);
      previous = d;
      if (r == 0) exact += d < 1e-6;
    }
  }
  EXPECT_GT(exact, eligible.count() * 9 / 10);
  EXPECT_EQ(sets.found(), eligible.count());
}
