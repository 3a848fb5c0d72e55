#pragma once
// Closing split seams: a boundary edge whose two end positions are exactly those of another boundary
// edge running the other way (as Blender meshes are split for UV seams or sharp edges, and PLY files
// store them) is merged with it, so that the texture runs across the seam instead of meeting a
// boundary there. Unlike repair_mesh's weld, only such edge pairs merge: vertices that merely touch
// elsewhere stay apart (merging them would make the mesh non-manifold), and the caller learns where
// every vertex went, to carry its own per-vertex data (sharp marks) across.
#include <cstdint>
#include <vector>

#include "surfsynth/hierarchy/hierarchy.hpp"

namespace surfsynth {

struct ZippedMesh {
  std::vector<Vec3> positions;     // the kept vertices, each at its smallest caller index's place
  std::vector<Triangle> faces;     // the caller's faces renumbered, those that lost a corner dropped
  std::vector<int32_t> new_index;  // #caller V: the vertex each caller vertex became
  int64_t merged_vertices = 0;     // caller vertices minus kept ones
};

// Pairs only unambiguous seams: one boundary edge each way between the two positions, on different
// vertices. Indices are not checked here beyond what the pairing reads (validate_mesh does that);
// throws InputError for an index outside the vertices.
ZippedMesh zip_split_seams(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces);

}  // namespace surfsynth
