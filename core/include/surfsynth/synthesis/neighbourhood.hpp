#pragma once
// Ordered face neighbourhoods with three-fold symmetry (§5.1, Figure 6).
// N(f) = (a_1..a_p, b_1..b_p, c_1..c_p): a_1, b_1, c_1 are the edge neighbours of f in clockwise order,
// and every entry is the end of a dual walk (a string of 'n'ext / 'p'revious edge crossings) rooted at
// one of f's three edges, the same walks in each block. Rotating by 120 degrees is re-rooting, i.e. a
// cyclic shift of the blocks. p = 4 (12 faces: vertex ring 1) at level 0, p = 12 (36 faces: vertex
// rings 1 and 2) above. At irregular vertices the walk is followed as if the valence were 6, so faces
// may repeat or be skipped (the paper accepts this); a walk that leaves the mesh gives kNone.
#include <cstdint>
#include <string_view>
#include <vector>

#include "surfsynth/hierarchy/hierarchy.hpp"

namespace surfsynth {

inline constexpr int kSmallNeighbourhood = 12;  // level 0
inline constexpr int kLargeNeighbourhood = 36;  // finer levels

// Neighbourhood size at level k (§6: 12 at level 0, 36 above).
inline int neighbourhood_size(int level) { return level == 0 ? kSmallNeighbourhood : kLargeNeighbourhood; }

// Local edge of f at which sector s (block a, b, c) is rooted: edges 0, 2, 1, clockwise around f.
inline constexpr int kSectorEdge[3] = {0, 2, 1};
// The face vertex a sector is attached to (the start of its root edge): v0, v2, v1. Used to match
// corner children through a rotation.
inline constexpr int kSectorVertex[3] = {0, 2, 1};

// The face reached from `face` by crossing its local edge `edge` and then following `code`, or kNone.
int32_t walk(const Level& level, int32_t face, int edge, std::string_view code);

// The same walk as a halfedge: 3 * (face reached) + (its local edge the walk entered by), or kNone.
int32_t walk_halfedge(const Level& level, int32_t face, int edge, std::string_view code);

// The walk undone: from the halfedge walk_halfedge returned, back across the entry edge and through
// `code` reversed, each 'n' taken as 'p' and each 'p' as 'n'. Returns the halfedge reached (3 * face +
// the local edge entered by); on a regular patch that is the start (face, edge) of the forward walk,
// next to an irregular vertex it may not be, and kNone where the walk leaves the mesh.
int32_t walk_back(const Level& level, int32_t halfedge, std::string_view code);

// The walk codes of one sector, in neighbourhood order (the first 4 reach vertex ring 1).
std::string_view sector_code(int index);
inline constexpr int kRingOneCodes = 4;

struct Neighbourhoods {
  int size = 0;                // 3p
  std::vector<int32_t> faces;  // #F x size, kNone where the walk left the mesh

  int block() const { return size / 3; }
  const int32_t* of(int32_t f) const { return faces.data() + static_cast<size_t>(f) * size; }
  // Entry `index` of f's neighbourhood rotated by `rotation` blocks (0, 1, 2 = 0, 120, 240 degrees).
  int32_t rotated(int32_t f, int rotation, int index) const {
    const int p = block();
    return of(f)[((index / p + rotation) % 3) * p + index % p];
  }
};

// All neighbourhoods of a level, in parallel. size is 12 or 36.
Neighbourhoods build_neighbourhoods(const Level& level, int size);
// The neighbourhoods of `faces` only, row t for faces[t] (a measure on a sample of a large level).
Neighbourhoods build_neighbourhoods(const Level& level, int size, const std::vector<int32_t>& faces);

// Analysis eligibility (§5.1): 1 where every walk succeeds and neither the face nor any face of its
// neighbourhood touches a boundary vertex.
std::vector<uint8_t> eligible_faces(const Level& level, const Neighbourhoods& neighbourhoods);

}  // namespace surfsynth
