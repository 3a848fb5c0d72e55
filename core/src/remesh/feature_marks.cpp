#include "surfsynth/remesh/feature_marks.hpp"

#include <algorithm>

namespace surfsynth {

using VH = OpenMesh::VertexHandle;
using EH = OpenMesh::EdgeHandle;
using HH = OpenMesh::HalfedgeHandle;

void mark_features(SurfaceMesh& mesh, const FeatureLines& lines) {
  for (const Edge& e : lines.edges) {
    const HH h = mesh.find_halfedge(mesh.vertex_handle(e[0]), mesh.vertex_handle(e[1]));
    if (!h.is_valid()) continue;
    mesh.status(mesh.edge_handle(h)).set_feature(true);
    mesh.status(mesh.vertex_handle(e[0])).set_feature(true);
    mesh.status(mesh.vertex_handle(e[1])).set_feature(true);
  }
  for (int32_t c : lines.corners) {
    mesh.status(mesh.vertex_handle(c)).set_feature(true);
    mesh.status(mesh.vertex_handle(c)).set_locked(true);
  }
}

FeatureLines marked_features(const SurfaceMesh& mesh) {
  FeatureLines lines;
  for (auto e : mesh.edges()) {
    if (!mesh.status(e).feature() || mesh.status(e).deleted()) continue;
    const HH h = mesh.halfedge_handle(e, 0);
    int32_t a = mesh.from_vertex_handle(h).idx(), b = mesh.to_vertex_handle(h).idx();
    if (a > b) std::swap(a, b);
    lines.edges.push_back({a, b});
  }
  std::sort(lines.edges.begin(), lines.edges.end());
  for (auto v : mesh.vertices())
    if (mesh.status(v).feature() && mesh.status(v).locked()) lines.corners.push_back(v.idx());
  return lines;
}

int feature_neighbours(const SurfaceMesh& mesh, VH v, VH out[2]) {
  int n = 0;
  for (auto h : mesh.voh_range(v)) {
    if (!mesh.status(mesh.edge_handle(h)).feature()) continue;
    if (n < 2) out[n] = mesh.to_vertex_handle(h);
    ++n;
  }
  return n;
}

VH split_keeping_features(SurfaceMesh& mesh, EH e, const SurfaceMesh::Point& p) {
  const HH h = mesh.halfedge_handle(e, 0);
  const VH a = mesh.from_vertex_handle(h), b = mesh.to_vertex_handle(h);
  const bool feature = mesh.status(e).feature();
  const VH v = mesh.add_vertex(p);
  mesh.split(e, v);
  if (feature) {
    mesh.status(v).set_feature(true);
    for (const VH end : {a, b}) mesh.status(mesh.edge_handle(mesh.find_halfedge(v, end))).set_feature(true);
  }
  return v;
}

void collapse_keeping_features(SurfaceMesh& mesh, HH h) {
  const VH from = mesh.from_vertex_handle(h), to = mesh.to_vertex_handle(h);
  VH ends[16];
  int n = 0;
  for (const VH v : {from, to})
    for (auto g : mesh.voh_range(v)) {
      const VH w = mesh.to_vertex_handle(g);
      if (w != from && w != to && mesh.status(mesh.edge_handle(g)).feature() && n < 16) ends[n++] = w;
    }
  mesh.collapse(h);
  for (int i = 0; i < n; ++i) {
    const HH g = mesh.find_halfedge(to, ends[i]);
    if (g.is_valid()) mesh.status(mesh.edge_handle(g)).set_feature(true);
  }
}

}  // namespace surfsynth
