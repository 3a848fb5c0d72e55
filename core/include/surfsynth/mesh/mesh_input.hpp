#pragma once
// Validation of a caller's triangle mesh, done once at the edge (docs/design.md "Mesh repair"). Everything past
// this point may assume a clean, consistently oriented, manifold triangulation.
#include <string>
#include <vector>

#include "surfsynth/hierarchy/hierarchy.hpp"

namespace surfsynth {

// A validated triangle mesh: only referenced vertices, faces ccw and consistently oriented per
// connected component, every edge on at most two faces, every vertex a single fan.
struct InputMesh {
  std::vector<Vec3> positions;         // #V (compacted: unreferenced input vertices dropped)
  std::vector<Triangle> faces;         // #F indices into positions, same order as the input faces
  std::vector<int32_t> input_vertex;   // #V: index of each vertex in the caller's array
  std::vector<int32_t> welded_into;    // #caller V: the caller's vertex each was welded into; empty: none were
  std::vector<std::string> notes;      // what was repaired (dropped vertices, flipped faces)
};

// Whether triangle (p, q, r) has no area: |u x w| <= 1e-12 |u| |w| for its edges u, w from p, a test
// relative to the triangle's own size, so that neither the unit nor the scale of a part matters.
bool degenerate_triangle(const Vec3& p, const Vec3& q, const Vec3& r);

// Throws InputError for what no repair can mend: an empty or too large mesh, indices outside the
// vertex array, NaN or infinite coordinates on a vertex a face uses.
void check_references(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces);

// Validates `vertices` (#V x 3) and `faces` (#F x 3, indices into vertices) and returns the clean mesh.
// Throws InputError, naming the first offending face, for: an empty mesh, out-of-range, negative or
// repeated indices, NaN or infinite coordinates, zero-area faces, duplicate faces, non-manifold edges
// or vertices, and non-orientable components. Inconsistent orientation on an orientable component is
// repaired by flipping faces to agree with the component's lowest-index face (and noted).
InputMesh validate_mesh(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces);

}  // namespace surfsynth
