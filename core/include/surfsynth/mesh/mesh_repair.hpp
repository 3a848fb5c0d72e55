#pragma once
// Repairing the messy meshes users bring (downloads, kit-bashes, CAD exports) where the repair is
// unambiguous, before the strict check of mesh_input.hpp: coincident vertices are welded, faces that
// lost their area or repeat another are dropped, and non-manifold edges and vertices are split into
// manifold pieces (as Blender's "Split Non-Manifold" and "Edge Split" do). Orientation is then made
// consistent by validate_mesh. What cannot be repaired stays an error: indices out of range, NaN or
// infinite coordinates, non-orientable pieces, and a mesh with nothing left.
#include <cstdint>
#include <string>
#include <vector>

#include "surfsynth/hierarchy/hierarchy.hpp"
#include "surfsynth/mesh/mesh_input.hpp"

namespace surfsynth {

// Vertices closer than this share of the bounding-box diagonal are one vertex (a split seam, a
// duplicate point): far below any edge a remesh keeps, far above float round-off of real meshes.
constexpr double kWeldTolerance = 1e-6;

// What the repair did, counted.
struct MeshRepairs {
  int64_t welded_vertices = 0;     // vertices merged into another within kWeldTolerance
  int64_t collapsed_faces = 0;     // faces whose corners welded together (or repeated an index)
  int64_t degenerate_faces = 0;    // faces of no area dropped
  int64_t duplicate_faces = 0;     // faces on the same three vertices as an earlier one, dropped
  int64_t nonmanifold_edges = 0;   // edges on more than two faces, split
  int64_t split_vertices = 0;      // vertices whose faces formed several fans: a copy per extra fan
  int64_t overlapping_faces = 0;   // faces folded onto a neighbour across a non-manifold edge, dropped
  int64_t stranded_faces = 0;      // faces left on a non-manifold edge whose fans stayed joined, dropped
  bool any() const {
    return welded_vertices || collapsed_faces || degenerate_faces || duplicate_faces || nonmanifold_edges ||
           split_vertices || overlapping_faces || stranded_faces;
  }
};

struct RepairedMesh {
  std::vector<Vec3> positions;      // #V (split vertices appear once per fan)
  std::vector<Triangle> faces;      // #F, the kept input faces in input order
  std::vector<int32_t> input_vertex;  // #V: the caller's vertex each one stands for
  std::vector<int32_t> input_face;    // #F: the caller's face each one is
  std::vector<int32_t> welded_into;   // #caller V: the caller's vertex each was welded into (or itself)
  MeshRepairs repairs;
  std::vector<std::string> notes;   // one per kind of repair made
};

// Repairs `vertices` and `faces` as described above; the inputs are not modified. Throws InputError
// for what cannot be repaired, naming the face or vertex.
RepairedMesh repair_mesh(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces);

// repair_mesh, then validate_mesh: a clean mesh whose notes say every repair (input_vertex refers to
// the caller's vertices).
InputMesh repair_and_validate(const std::vector<Vec3>& vertices, const std::vector<Triangle>& faces,
                              MeshRepairs* repairs = nullptr);

}  // namespace surfsynth
