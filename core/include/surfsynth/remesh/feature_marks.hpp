#pragma once
// Feature lines carried on an OpenMesh mesh while it is remeshed: a feature edge has the edge status
// bit `feature`, a vertex on a feature line the vertex bit `feature`, and a corner is also `locked`
// (nothing moves it). The edit operations here keep the marks true through splits and collapses.
#include "surfsynth/remesh/feature_lines.hpp"
#include "surfsynth/mesh/surface_mesh.hpp"

namespace surfsynth {

// Sets the marks of `lines` (vertex numbers of `mesh`); clears none.
void mark_features(SurfaceMesh& mesh, const FeatureLines& lines);

// The marked feature edges and corners (mesh without deleted elements, so numbers match
// from_surface_mesh).
FeatureLines marked_features(const SurfaceMesh& mesh);

inline bool on_feature(const SurfaceMesh& mesh, OpenMesh::VertexHandle v) { return mesh.status(v).feature(); }
inline bool is_feature(const SurfaceMesh& mesh, OpenMesh::EdgeHandle e) { return mesh.status(e).feature(); }

// The other ends of v's feature edges: their count, up to two of them in `out`.
int feature_neighbours(const SurfaceMesh& mesh, OpenMesh::VertexHandle v, OpenMesh::VertexHandle out[2]);

// Splits e at a new vertex at p; when e is a feature edge, both halves and the new vertex are too.
OpenMesh::VertexHandle split_keeping_features(SurfaceMesh& mesh, OpenMesh::EdgeHandle e,
                                              const SurfaceMesh::Point& p);

// Collapses h (from -> to); a feature edge of `from` or `to` that the collapse merges with a plain
// edge stays a feature edge.
void collapse_keeping_features(SurfaceMesh& mesh, OpenMesh::HalfedgeHandle h);

}  // namespace surfsynth
