#pragma once
// The steps of isotropic remeshing (Botsch and Kobbelt 2004, "A remeshing approach to
// multiresolution modeling"; notes §3.4) on an OpenMesh mesh, used by remesh() (§4.2). Each step
// returns how many operations it performed. None changes the topology (components, genus, loops).
#include <cstdint>
#include <vector>

#include "surfsynth/closest_point.hpp"
#include "surfsynth/surface_mesh.hpp"

namespace surfsynth {

// The input surface that remeshed vertices are projected back onto.
struct ReferenceSurface {
  ClosestPointTree surface;   // the input triangles
  ClosestPointTree boundary;  // the input boundary edges; empty for a closed input
  ReferenceSurface(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces);
};

// Splits every edge longer than `high` at its midpoint, repeatedly (at most 12 passes).
int64_t split_long_edges(SurfaceMesh& mesh, double high);

// Collapses edges shorter than `low` unless that would create an edge longer than `high`, flip a
// face, or change the topology; boundary vertices only move along the boundary. Deletes elements
// (call garbage_collection afterwards).
int64_t collapse_short_edges(SurfaceMesh& mesh, double low, double high);

// Flips edges that lower sum over the four touched vertices of (valence - target)^2
// + parity_weight * [interior and odd valence]; target 6 inside, 4 on the boundary. Visits edges in
// an order drawn from `seed`; at most `passes` passes.
int64_t equalize_valences(SurfaceMesh& mesh, double parity_weight, uint64_t seed, int passes = 4);

// One round of tangential area-weighted smoothing (interior vertices within their tangent plane,
// boundary vertices along the boundary), then projection onto the reference. `step` in (0, 1].
void tangential_relaxation(SurfaceMesh& mesh, const ReferenceSurface& reference, double step = 1.0);

// Moves every vertex to its closest point on the reference (boundary vertices: on its boundary).
void project_to_reference(SurfaceMesh& mesh, const ReferenceSurface& reference);

// Interior vertices of odd valence.
int64_t count_odd_interior(const SurfaceMesh& mesh);

// Deterministic 64-bit mixer used for all seeded choices on the surface side (splitmix64).
uint64_t mix_seed(uint64_t x);

}  // namespace surfsynth
